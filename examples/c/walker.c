/*
 * A walker planned cycle after cycle along a path through Amble's C ABI:
 * a 12 m walkway with a bend, a bollard and a pedestrian crossing ahead.
 * Each cycle builds the world from "perception", plans from the measured
 * state into a buffer, and moves the walker along the plan for one cycle
 * (as a device executing it would). It stops at the walkway's end, where
 * the planner brings the walker to rest.
 *
 * Build and run (examples/c/run.sh does this):
 *   cargo build -p amble-capi
 *   cc -std=c99 -Wall -Wextra -Werror -I crates/amble-capi/include \
 *      examples/c/walker.c target/debug/libamble_capi.a -lpthread -ldl -lm -o walker
 *   ./walker
 *
 * Exits 0 when the walker comes to rest near the end with every planned
 * value finite and no error; 1 otherwise, with amble_last_error() on stderr.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "amble.h"

#define CYCLES 200
#define DT 0.1 /* s: one planning cycle, the planner's grid step */

static int fail(const char *what, AmbleCode code) {
    fprintf(stderr, "%s failed (code %d): %s\n", what, (int)code, amble_last_error());
    return 1;
}

/* The plan's state at time t, linearly between its samples. */
static AmbleTrajectoryPoint sample_at(const AmbleTrajectoryPoint *plan, size_t n, double t) {
    size_t i = 0;
    while (i + 1 < n && plan[i + 1].t <= t) {
        i++;
    }
    if (i + 1 >= n) {
        return plan[n - 1];
    }
    const AmbleTrajectoryPoint *a = &plan[i], *b = &plan[i + 1];
    double w = (t - a->t) / (b->t - a->t);
    AmbleTrajectoryPoint p = {
        t,
        a->x + w * (b->x - a->x),
        a->y + w * (b->y - a->y),
        a->heading + w * (b->heading - a->heading),
        a->v + w * (b->v - a->v),
        a->a + w * (b->a - a->a),
        a->kappa + w * (b->kappa - a->kappa),
    };
    return p;
}

int main(void) {
    AmblePlanner *planner = NULL;
    AmbleCode code = amble_planner_new("proposed", "walker", NULL, &planner);
    if (code != AMBLE_CODE_OK) {
        return fail("amble_planner_new", code);
    }

    const double path[] = {0.0, 0.0, 6.0, 0.0, 12.0, 2.0};
    const double end_x = 12.0, end_y = 2.0;
    static AmbleTrajectoryPoint plan[AMBLE_MAX_TRAJECTORY_POINTS];
    AmbleState state = {0.0, 0.3, -0.1, 0.0, 0.0, 0.0};
    int emergencies = 0, finite = 1;
    double max_v = 0.0;

    for (int cycle = 0; cycle < CYCLES; cycle++) {
        /* perception: a bollard and a pedestrian crossing at 0.4 m/s */
        AmbleCircle circles[2] = {
            {3.0, 0.5, 0.15, 0.0, 0.0},
            {8.0, -3.0 + 0.4 * state.t, 0.3, 0.0, 0.4},
        };
        AmbleWorldSpec spec = {path, 3, 1.3, 1.3, state.t, circles, 2, NULL, 0};
        AmbleWorld *world = NULL;
        code = amble_world_new(&spec, &world);
        if (code != AMBLE_CODE_OK) {
            amble_planner_free(planner);
            return fail("amble_world_new", code);
        }

        size_t n = 0;
        AmblePlanStatus status = AMBLE_PLAN_STATUS_OK;
        code = amble_plan(planner, world, &state, plan, AMBLE_MAX_TRAJECTORY_POINTS, &n, &status);
        amble_world_free(world);
        if (code != AMBLE_CODE_OK) {
            amble_planner_free(planner);
            return fail("amble_plan", code);
        }
        if (status == AMBLE_PLAN_STATUS_EMERGENCY) {
            emergencies++;
        }
        for (size_t i = 0; i < n; i++) {
            const AmbleTrajectoryPoint *q = &plan[i];
            if (!(isfinite(q->t) && isfinite(q->x) && isfinite(q->y) && isfinite(q->heading) &&
                  isfinite(q->v) && isfinite(q->a) && isfinite(q->kappa))) {
                finite = 0;
            }
        }

        /* the walker follows the plan for one cycle */
        AmbleTrajectoryPoint next = sample_at(plan, n, state.t + DT);
        AmbleState moved = {next.t, next.x, next.y, next.heading, next.v, next.a};
        state = moved;
        if (state.speed > max_v) {
            max_v = state.speed;
        }
        if (cycle % 20 == 0) {
            printf("t = %5.1f s  x = %6.2f  y = %5.2f  v = %4.2f m/s  %s, %zu points\n", state.t,
                   state.x, state.y, state.speed,
                   status == AMBLE_PLAN_STATUS_OK ? "ok" : "emergency", n);
        }
        if (state.speed < 0.01 && cycle > 20) {
            break;
        }
    }
    amble_planner_free(planner);

    double to_end = hypot(end_x - state.x, end_y - state.y);
    printf("t = %.1f s: %.2f m before the end at %.2f m/s; top speed %.2f m/s; %d emergency cycles\n",
           state.t, to_end, state.speed, max_v, emergencies);
    if (!finite) {
        fprintf(stderr, "a planned value is not finite\n");
        return 1;
    }
    if (to_end > 1.0 || state.speed > 0.05) {
        fprintf(stderr, "the walker did not come to rest near the end\n");
        return 1;
    }
    return 0;
}

#ifndef AMBLE_H
#define AMBLE_H

/* Generated from crates/amble-capi/src/lib.rs by `cargo xtask capi-header` (cbindgen): do not edit. */

#include <stddef.h>
#include <stdint.h>

/**
 * The most points a plan can have: the planner refuses a configuration
 * of more than `amble::MAX_STEPS` grid steps, and a plan has one point per
 * step and its start. A buffer this long never gets
 * [`AmbleCode::BufferTooSmall`].
 */
#define AMBLE_MAX_TRAJECTORY_POINTS 2001

/**
 * What an entry point returns. Anything but `Ok` leaves a message in
 * [`amble_last_error`].
 */
typedef enum AmbleCode {
  /**
   * Success.
   */
  AMBLE_CODE_OK = 0,
  /**
   * A required pointer argument is null (the message names it).
   */
  AMBLE_CODE_NULL_POINTER = 1,
  /**
   * An argument is invalid: NaN or infinite, out of range, not UTF-8,
   * an unknown method, a world the builder refuses (the message names
   * the field).
   */
  AMBLE_CODE_INVALID_ARGUMENT = 2,
  /**
   * A device profile or configuration file does not load or holds a
   * bad value (the message names the file, the field and the line).
   */
  AMBLE_CODE_LOAD = 3,
  /**
   * The planner refused the state: a field out of physical range, the
   * device off the path or facing away from it (named in the message).
   * The planner's previous plan is forgotten (as it is after a state
   * with a NaN field, which is `InvalidArgument`).
   */
  AMBLE_CODE_PLAN = 4,
  /**
   * The trajectory buffer is too small: `*written` holds the number of
   * points needed and nothing was written (the plan is kept).
   */
  AMBLE_CODE_BUFFER_TOO_SMALL = 5,
  /**
   * A panic inside Amble was caught at the boundary (a bug: please
   * report the message).
   */
  AMBLE_CODE_PANIC = 6,
} AmbleCode;

/**
 * The status of a plan.
 */
typedef enum AmblePlanStatus {
  /**
   * A feasible candidate was selected.
   */
  AMBLE_PLAN_STATUS_OK = 0,
  /**
   * No candidate was feasible: the trajectory is the emergency stop
   * within the device's brake and jerk limits.
   */
  AMBLE_PLAN_STATUS_EMERGENCY = 1,
} AmblePlanStatus;

/**
 * A planner and its previous plan (opaque; [`amble_planner_new`],
 * [`amble_planner_free`]).
 */
typedef struct AmblePlanner AmblePlanner;

/**
 * A checked world (opaque; [`amble_world_new`], [`amble_world_free`]).
 */
typedef struct AmbleWorld AmbleWorld;

/**
 * A circular obstacle: static when its velocity is zero, otherwise a
 * tracked agent moving at constant velocity from `(x, y)` at the world's
 * time.
 */
typedef struct AmbleCircle {
  /**
   * Centre x at the world's time, m.
   */
  double x;
  /**
   * Centre y, m.
   */
  double y;
  /**
   * Radius, m (> 0).
   */
  double radius;
  /**
   * Velocity x, m/s.
   */
  double vx;
  /**
   * Velocity y, m/s.
   */
  double vy;
} AmbleCircle;

/**
 * A static polygonal obstacle: `n_points` vertices `(x, y)` in the world
 * frame, `points` holding `2 * n_points` numbers.
 */
typedef struct AmblePolygon {
  /**
   * `x0, y0, x1, y1, …`, m.
   */
  const double *points;
  /**
   * Number of vertices (≥ 3).
   */
  size_t n_points;
} AmblePolygon;

/**
 * What a world is built from: the reference path (a polyline from the
 * device's global planner), the corridor's constant widths and the
 * obstacles. Arrays may be null when their count is 0.
 */
typedef struct AmbleWorldSpec {
  /**
   * `x0, y0, x1, y1, …`, m: `2 * n_points` numbers.
   */
  const double *path;
  /**
   * Number of path points (≥ 2).
   */
  size_t n_points;
  /**
   * Distance from the path to the corridor's left edge, m (≥ 0).
   */
  double left;
  /**
   * Distance from the path to the corridor's right edge, m (≥ 0).
   */
  double right;
  /**
   * Time of the obstacles' positions, s.
   */
  double t;
  /**
   * Circles (static or moving).
   */
  const struct AmbleCircle *circles;
  /**
   * Number of circles.
   */
  size_t n_circles;
  /**
   * Static polygons.
   */
  const struct AmblePolygon *polygons;
  /**
   * Number of polygons.
   */
  size_t n_polygons;
} AmbleWorldSpec;

/**
 * The device's measured state at one instant (odometry, localisation).
 */
typedef struct AmbleState {
  /**
   * Time, s (the clock of the world's obstacles).
   */
  double t;
  /**
   * Position x, m.
   */
  double x;
  /**
   * Position y, m.
   */
  double y;
  /**
   * Heading, rad.
   */
  double heading;
  /**
   * Speed along the heading, m/s.
   */
  double speed;
  /**
   * Tangential acceleration, m/s².
   */
  double accel;
} AmbleState;

/**
 * One sample of a planned trajectory.
 */
typedef struct AmbleTrajectoryPoint {
  /**
   * Time, s.
   */
  double t;
  /**
   * Position x, m.
   */
  double x;
  /**
   * Position y, m.
   */
  double y;
  /**
   * Heading, rad.
   */
  double heading;
  /**
   * Speed, m/s.
   */
  double v;
  /**
   * Tangential acceleration, m/s².
   */
  double a;
  /**
   * Curvature, 1/m.
   */
  double kappa;
} AmbleTrajectoryPoint;

#ifdef __cplusplus
extern "C" {
#endif // __cplusplus

/**
 * Creates a planner.
 *
 * - `method`: `"baseline"`, `"proposed"`, `"regulation_only"` or
 *   `"momentum_only"`; null: `"proposed"`.
 * - `device`: `"walker"`, `"car"`, or the path of a device profile (TOML)
 *   or URDF; null: the bundled walker.
 * - `config`: the path of a planner configuration (TOML, every field of
 *   `configs/default.toml`); null: the defaults.
 *
 * On success `*out` is the planner, to be freed with
 * [`amble_planner_free`]; otherwise `*out` is left as it was.
 *
 * # Safety
 * Each string argument is null or NUL-terminated; `out` is null or
 * points to writable storage for one pointer.
 */
enum AmbleCode amble_planner_new(const char *method,
                                 const char *device,
                                 const char *config,
                                 struct AmblePlanner **out);

/**
 * Frees a planner made by [`amble_planner_new`]; null is a no-op.
 *
 * # Safety
 * `planner` is null or a pointer from [`amble_planner_new`] not yet
 * freed.
 */
void amble_planner_free(struct AmblePlanner *planner);

/**
 * Forgets the planner's previous plan: the next [`amble_plan`] starts
 * from its measured state.
 *
 * # Safety
 * `planner` is null or a live pointer from [`amble_planner_new`].
 */
enum AmbleCode amble_planner_reset(struct AmblePlanner *planner);

/**
 * Builds a checked world from `spec` (every value is checked: a NaN, a
 * negative width, a path of fewer than 2 points, a polygon of fewer than
 * 3 vertices are [`AmbleCode::InvalidArgument`] naming the field, as
 * ``world: `path[3].x` is not finite (NaN)``).
 *
 * On success `*out` is the world, to be freed with [`amble_world_free`].
 *
 * # Safety
 * `spec` is null or points to a spec whose arrays hold their counts of
 * items (each may be null when its count is 0, and each polygon's
 * `points` holds `2 * n_points` numbers); `out` is null or points to
 * writable storage for one pointer.
 */
enum AmbleCode amble_world_new(const struct AmbleWorldSpec *spec, struct AmbleWorld **out);

/**
 * Frees a world made by [`amble_world_new`]; null is a no-op.
 *
 * # Safety
 * `world` is null or a pointer from [`amble_world_new`] not yet freed.
 */
void amble_world_free(struct AmbleWorld *world);

/**
 * One planning cycle from the measured `state` on `world`, the
 * trajectory written into `buffer` (`capacity` points; a buffer of
 * [`AMBLE_MAX_TRAJECTORY_POINTS`] always suffices).
 *
 * On [`AmbleCode::Ok`], `*written` is the number of points written and
 * `*status` the plan's status; on [`AmbleCode::BufferTooSmall`],
 * `*written` is the number needed. The planner keeps the plan as the
 * next cycle's previous plan.
 *
 * # Safety
 * `planner` and `world` are null or live pointers from this library;
 * `state` is null or points to a state; `buffer` is null or points to
 * `capacity` writable points; `written` and `status` are null or point
 * to writable storage.
 */
enum AmbleCode amble_plan(struct AmblePlanner *planner,
                          const struct AmbleWorld *world,
                          const struct AmbleState *state,
                          struct AmbleTrajectoryPoint *buffer,
                          size_t capacity,
                          size_t *written,
                          enum AmblePlanStatus *status);

/**
 * The message of the last failed call on this thread (`""` after a call
 * that succeeded). The pointer stays valid until the next call into this
 * library on the same thread; copy the text to keep it.
 */
const char *amble_last_error(void);

#ifdef __cplusplus
}  // extern "C"
#endif  // __cplusplus

#endif  /* AMBLE_H */

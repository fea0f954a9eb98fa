//! amble-feasibility: Feasibility checks per reason and collision with parry2d.

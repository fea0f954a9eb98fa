//! amble: Amble: smooth, temporally consistent trajectories for assistive navigation.

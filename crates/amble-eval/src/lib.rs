//! amble-eval: Closed-loop simulation and the metrics of METRICS.md.

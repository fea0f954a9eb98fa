//! amble-momentum: Momentum-aware local trajectory optimisation (batched LQ with faer, QP polish with clarabel).

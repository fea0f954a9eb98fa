//! amble-sampling: Quartic/quintic polynomials and trajectory clusters in the Frenet frame.

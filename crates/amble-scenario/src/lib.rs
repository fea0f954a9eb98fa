//! amble-scenario: Loaders for CommonRoad XML and the Amble walkway format.

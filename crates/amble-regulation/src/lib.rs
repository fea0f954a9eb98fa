//! amble-regulation: Endpoint regulation: evenly spaced terminal states in a bounded deviation region.

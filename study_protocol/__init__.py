"""Study configuration, counterbalanced condition orders, the phase plan and resuming."""

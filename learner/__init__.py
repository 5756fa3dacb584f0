"""The ICREATe learner (Celemin & Kober), its ablations and baselines."""

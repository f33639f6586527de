"""Analysis layer: FCR prequalification checks, tuning, Pareto fronts and baselines, measured-GVO
comparison. No argparse and no matplotlib here."""

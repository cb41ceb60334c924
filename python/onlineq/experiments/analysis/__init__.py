"""What the studies share: statistics (`stats`), the paper's shared cells (`cells`), the η × λ grid
machinery (`grids`, `grid_studies`), the findings' measures (`paper_findings`), the result of an
experiment (`experiment_result`) and the analyses of a store (`analyse`). It imports the engine,
never a study."""

"""The paper's experiments, one module per figure or table (Figs. 4-5 and Tables 1-2 each share
one): `grid_figures`, `rule_tables`, `figure_6`, `table_3`, `figure_7`, `figure_8`,
`seed_statistics`, `findings`. Registered by `onlineq.experiments`, in report order."""

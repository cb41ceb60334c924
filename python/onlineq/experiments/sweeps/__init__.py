"""The sweep engine: a sweep's spec (`spec`), the registry of experiments (`registry`), the results
store (`store`), one run (`job`), the sweep (`runner`), where jobs run (`backends`, `reaper`), the
side runs (`side_runs`) and the sweep of a selection (`selection`). It imports nothing of the
analysis or the studies."""

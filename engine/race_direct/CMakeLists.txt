# race_direct/: the full-race benchmark (§VI-B): the whole race as one minimum-time problem on the
# lap NLP's model and grid, against which Problem 1's decomposition is measured.
pitwall_engine_library(pitwall_race_direct pitwall_lap pitwall_track)

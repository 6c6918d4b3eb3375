# analysis/: what a solved lap shows a person: its corners, its corner and braking zones and
# where it lifts and coasts (the lap report and the Fig. 5 plot).
pitwall_engine_library(pitwall_analysis pitwall_lap pitwall_qss)

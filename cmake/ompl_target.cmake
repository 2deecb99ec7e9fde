# OMPL planner: target voxroad_ompl.

"""Planners of the paper's introduction beside DAPF: sampling-based ones from OMPL (optional
extra `sampling`) and a maximum-clearance roadmap on the Voronoi diagram of the boundary."""

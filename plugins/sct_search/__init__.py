"""sct_search: grounded heuristic-search planners (lazy GBFS with hFF, A* with hmax)."""

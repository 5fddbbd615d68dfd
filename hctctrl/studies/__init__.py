"""Studies at scale: workspace maps over many configurations, on Dask (imported lazily)."""

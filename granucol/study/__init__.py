"""Many columns.

Modules:
    sweep  sweep files, members run as processes locally or on Dask, results tables and fits

May import: errors, core, io, analysis, pipeline.
"""

# Export writers: target voxroad_export.

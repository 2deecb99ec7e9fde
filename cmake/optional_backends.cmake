# Optional map readers with heavy dependencies (OctoMap, PCL): targets voxroad_io_octomap, voxroad_io_pcl.

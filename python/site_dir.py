"""Prints the folder `cmake --install` puts the voxroad package in, for the install prefix argv[1].

The interpreter's own site folder when it lies under that prefix (Debian's python3 with the
prefix /usr/local: /usr/local/lib/python3.X/dist-packages, which is on its sys.path); otherwise
<prefix>/lib/python3.X/site-packages, which the user adds to PYTHONPATH.
"""
import os
import sys
import sysconfig

prefix = os.path.abspath(sys.argv[1])
default = sysconfig.get_path("platlib")
if default.startswith(prefix + os.sep):
    print(default)
else:
    print(sysconfig.get_path("platlib", "posix_prefix", vars={"base": prefix, "platbase": prefix}))

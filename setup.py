# catkin_python_setup(): the evaluation helpers (python/monoquad_eval) on the workspace's
# PYTHONPATH, for the monitors, the tools in scripts/ and the rostest checkers.
from setuptools import setup

from catkin_pkg.python_setup import generate_distutils_setup

setup(**generate_distutils_setup(packages=["monoquad_eval"], package_dir={"": "python"}))

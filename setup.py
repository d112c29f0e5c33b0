# The catkin Python package pcc_lab (src/pcc_lab: shared Python of the nodes, scripts and tests), installed
# by catkin_python_setup() in CMakeLists.txt. Not for pip: build the catkin package.
from catkin_pkg.python_setup import generate_distutils_setup
from setuptools import setup

setup(**generate_distutils_setup(packages=["pcc_lab"], package_dir={"": "src"}))

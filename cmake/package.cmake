# The Debian package: `cpack --config build/CPackConfig.cmake` writes
# sacrwb_VERSION_amd64.deb (docs/install.md), installed to /usr by the rules of
# cmake/install.cmake. Depends: dpkg-shlibdeps' reading of the binaries, the programs sacrwb
# runs as subprocesses (netconvert from sumo, gnuplot for figures), the Python module's
# interpreter and numpy, and OpenBLAS (without it LibTorch runs on the reference BLAS).
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME sacrwb)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "risk-aware Soft Actor-Critic for vehicles at unsignalized intersections")
# Debian's lines of at most 80 characters.
set(CPACK_PACKAGE_DESCRIPTION
    "sacrwb simulates a four-way crossroads without traffic lights, trains the
risk-aware SAC policy SAC-RWB and a learned intersection manager, and measures
them beside rule controllers (AIM, timed slots, a lookahead ordering manager)
on one protocol. The package holds the command-line tool, the C++ libraries
with a CMake package, the Python module, and the shipped models and configs.")
set(CPACK_PACKAGE_CONTACT "sacrwb developers <sacrwb@users.noreply.github.com>")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_RESOURCE_FILE_LICENSE ${PROJECT_SOURCE_DIR}/LICENSE)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS
    "sumo, gnuplot-nox, python3 (>= 3.11), python3 (<< 3.12), python3-numpy, libopenblas0-pthread")
# What find_package(sacrwb) needs to build a program of one's own against the libraries.
set(CPACK_DEBIAN_PACKAGE_SUGGESTS
    "cmake, g++, libtorch-dev, libtomlplusplus-dev, nlohmann-json3-dev")
# The package is built in CI's test too: gzip is several times faster than xz at this size.
set(CPACK_DEBIAN_COMPRESSION_TYPE gzip)
include(CPack)

#!/usr/bin/env bash
# Build the two FMI checkers that tests/test_fmu_external_tools.py and .ci/run use when they are
# on PATH, from source trees you have unpacked (this script downloads nothing):
#
#   .ci/build_fmi_tools.sh PREFIX [REFERENCE_FMUS_DIR] [FMUCHECKER_DIR FMIL_DIR]
#
# REFERENCE_FMUS_DIR  github.com/modelica/Reference-FMUs at c8d4e6d (v0.0.39, June 2025; fmusim was
#                     removed from the repository in July 2026). Built against Debian's
#                     SUNDIALS 6, libxml2 and minizip:
#                     apt-get install libsundials-dev libxml2-dev libminizip-dev
#                     (about 5 s of CPU).
# FMUCHECKER_DIR      github.com/modelica-tools/FMUComplianceChecker (c704b98, 2023), with
# FMIL_DIR            github.com/modelon-community/fmi-library at tag 2.0.3, which the checker's
#                     CMake project would otherwise clone itself; needs cmake < 4 (FMIL's
#                     cmake_minimum_required is 2.8). About 40 s of CPU.
#
# Installs PREFIX/bin/fmusim and PREFIX/bin/fmuCheck.linux64; put PREFIX/bin on PATH.
set -euo pipefail
prefix="$(mkdir -p "$1/bin" && cd "$1" && pwd)"
rfmu="${2:-}"
fcc="${3:-}"
fmil="${4:-}"

if [ -n "$rfmu" ]; then
  cd "$rfmu/fmusim"
  # SUNDIALS 6 takes a void* communicator where 7 has SUN_COMM_NULL.
  gcc -O2 -w -DSUN_COMM_NULL=NULL '-DFMUSIM_VERSION="0.0.39"' -I. -I../include -I/usr/include/libxml2 \
    -I/usr/include/minizip \
    FMIUtil.c FMIEuler.c FMICVode.c FMIModelDescription.c FMIBuildDescription.c FMIRecorder.c FMIZip.c \
    FMISimulation.c FMIStaticInput.c FMI1CSSimulation.c FMI1MESimulation.c FMI2CSSimulation.c \
    FMI2MESimulation.c FMI3CSSimulation.c FMI3MESimulation.c fmusim.c miniunzip.c csv.c \
    ../src/FMI.c ../src/FMI1.c ../src/FMI2.c ../src/FMI3.c ../src/structured_variable_name.yy.c \
    ../src/structured_variable_name.tab.c \
    -o "$prefix/bin/fmusim" -lxml2 -lminizip -lz -lsundials_cvode -lsundials_nvecserial \
    -lsundials_sunmatrixdense -lsundials_sunlinsoldense -ldl -lm
  "$prefix/bin/fmusim" --version
  cd - > /dev/null
fi

if [ -n "$fcc" ]; then
  cmake_bin="$(command -v /usr/bin/cmake || command -v cmake)"
  build="$(mktemp -d)"
  trap 'rm -rf "$build"' EXIT
  cp -r "$fcc" "$build/src"
  rm -rf "$build/src/FMIL"
  cp -r "$fmil" "$build/src/FMIL"
  # Use the FMIL tree given instead of cloning it, and drop a dependency on files (not targets)
  # that CMake >= 3.19 refuses.
  sed -i -e 's|GIT_REPOSITORY "https://github.com/modelon-community/fmi-library.git"|DOWNLOAD_COMMAND ""|' \
         -e 's|GIT_TAG 2.0.3||' \
         -e 's|^add_dependencies(fmil ${CMAKE_BINARY_DIR}/CMakeCache.txt  ${FMUCHK_HOME}/CMakeLists.txt)||' \
         "$build/src/CMakeLists.txt"
  mkdir "$build/build"
  cd "$build/build"
  "$cmake_bin" -DFMUCHK_INSTALL_PREFIX="$build/install" ../src > cmake.log
  make -j"$(nproc)" install > make.log
  cp "$build/install/fmuCheck.linux64" "$prefix/bin/"
  cd - > /dev/null
  "$prefix/bin/fmuCheck.linux64" -v || true
fi

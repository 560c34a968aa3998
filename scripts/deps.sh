# Sourced by setup.sh and test.sh: installs the Debian packages dfcont builds with, if missing.
DFCONT_PACKAGES="cmake g++ make pkg-config libeigen3-dev libsundials-dev coinor-libipopt-dev \
libboost-program-options-dev libmuparser-dev nlohmann-json3-dev libgtest-dev libbenchmark-dev clang-14 libclang-rt-14-dev librsvg2-bin \
python3-dev python3-pybind11 python3-numpy python3-pytest libopenmpi-dev openmpi-bin"

ensure_deps() {
  local missing=()
  for p in $DFCONT_PACKAGES; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  echo "dfcont: installing missing Debian packages: ${missing[*]}" >&2
  local sudo=""
  [ "$(id -u)" -ne 0 ] && sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${missing[@]}"
}

configure_and_build() {
  if [ ! -f build/CMakeCache.txt ]; then
    # With MPI (OpenMPI is installed above): mpirun -n N dfcont study ... and its test.
    cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DDFCONT_MPI=ON
  fi
  cmake --build build -j"$(nproc)"
}

#!/usr/bin/env bash
# Installs Intel's CPU OpenCL runtime (the oneAPI "intel-opencl-rt" wheels from PyPI) next to
# PoCL, for measuring blobcast on a second OpenCL implementation (docs/devices.md). Not a test
# dependency: the tests run on PoCL alone.
#
# Everything goes under one folder (default ~/.local/share/blobcast/intel-opencl, or $1):
#   venv/          a Python venv holding the wheels (intel-opencl-rt, intel-cmplr-lib-rt, tbb)
#   vendors/       an ICD file naming the full path of libintelocl.so
# The system's ICD loader (ocl-icd, Debian's libOpenCL.so.1) stays the one blobcast links: the
# wheel's own libOpenCL.so is never put on the library path, so PoCL stays visible beside Intel.
# Prints the environment lines that make the runtime visible; safe to run again.
set -euo pipefail

prefix="${1:-${HOME}/.local/share/blobcast/intel-opencl}"
venv="${prefix}/venv"
vendors="${prefix}/vendors"
python="${PYTHON:-python3}"

command -v "${python}" >/dev/null || { echo "install-intel-opencl: no ${python} on PATH" >&2; exit 1; }
if [ ! -x "${venv}/bin/pip" ]; then
  mkdir -p "${prefix}"
  "${python}" -m venv "${venv}" || {
    echo "install-intel-opencl: '${python} -m venv' failed (Debian: apt-get install python3-venv)" >&2
    exit 1
  }
fi
"${venv}/bin/pip" install --quiet --disable-pip-version-check intel-opencl-rt intel-cmplr-lib-rt tbb

# libintelocl.so finds its own libraries (tbb, imf, svml, ...) through its RUNPATH ($ORIGIN).
# One exception: a process that already loaded Debian's older libtbb.so.12 (blobcast's bench
# module does, through OpenImageIO) hands that one to the runtime, whose device then fails to
# start. So lib/ holds links to the wheel's TBB alone, first on LD_LIBRARY_PATH (oneTBB keeps its
# ABI within a soname, so the newer one serves OpenImageIO too). The wheel's libOpenCL.so is
# never put on the library path: the system's ICD loader stays the one that lists PoCL.
libintelocl="$(find "${venv}" -name 'libintelocl.so' -print -quit)"
[ -n "${libintelocl}" ] || { echo "install-intel-opencl: libintelocl.so not found under ${venv}" >&2; exit 1; }
libdir="${prefix}/lib"
rm -rf "${libdir}"
mkdir -p "${libdir}"
for f in "$(dirname "${libintelocl}")"/libtbb*.so*; do
  [ -e "$f" ] && ln -s "$f" "${libdir}/$(basename "$f")"
done

mkdir -p "${vendors}"
echo "${libintelocl}" >"${vendors}/intel-cpu.icd"
# PoCL next to Intel: the same loader reads only OCL_ICD_VENDORS when it is set, so list
# the system's ICD files there too.
for icd in /etc/OpenCL/vendors/*.icd; do
  [ -e "${icd}" ] && ln -sf "${icd}" "${vendors}/$(basename "${icd}")"
done

env_file="${prefix}/env.sh"
cat >"${env_file}" <<EOF
# Intel's CPU OpenCL runtime next to the system's ICDs (written by scripts/install-intel-opencl.sh)
export OCL_ICD_VENDORS="${vendors}"
export LD_LIBRARY_PATH="${libdir}\${LD_LIBRARY_PATH:+:\${LD_LIBRARY_PATH}}"
EOF

echo "install-intel-opencl: Intel CPU runtime: ${libintelocl}"
echo "install-intel-opencl: to use it (with PoCL still listed), run or source:"
echo
cat "${env_file}" | grep '^export'
echo
echo "install-intel-opencl: (or: source ${env_file}); check with 'clinfo -l' and 'blobcast devices'"
if command -v clinfo >/dev/null; then
  OCL_ICD_VENDORS="${vendors}" LD_LIBRARY_PATH="${libdir}" clinfo -l 2>/dev/null | grep -q 'Intel(R) OpenCL' ||
    { echo "install-intel-opencl: clinfo -l does not list Intel(R) OpenCL with OCL_ICD_VENDORS=${vendors}" >&2; exit 1; }
  echo "install-intel-opencl: clinfo -l lists Intel(R) OpenCL"
fi

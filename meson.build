project('dem_asphalt', 'c', 'cython',
  version: '0.1.0',
  meson_version: '>=1.4',
  default_options: ['buildtype=release', 'b_ndebug=if-release', 'c_std=c11'])

py = import('python').find_installation(pure: false)
# OpenMP is optional: found -> the kernels run their prange loops in parallel, absent -> serial,
# with bitwise the same results (every loop writes per-item results, no reductions across items).
omp_dep = dependency('openmp', required: false)
m_dep = meson.get_compiler('c').find_library('m', required: false)

subdir('dem_asphalt')

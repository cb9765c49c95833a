py.install_sources('__init__.py', subdir: 'dem_asphalt/_core')

cython_args = ['-X', 'boundscheck=False', '-X', 'wraparound=False', '-X', 'cdivision=True',
               '-X', 'initializedcheck=False', '-X', 'language_level=3']
c_args = ['-O3', '-fno-math-errno']

# the laws' engine kernels (law_kernels, dem_asphalt/meson.build) and the shared ones
kernels = ['_binder_film.pyx', '_openmp.pyx', '_neighbours.pyx']
foreach k : law_kernels
  kernels += k.replace('_core/', '')
endforeach
foreach src : kernels
  py.extension_module(src.replace('.pyx', ''), src,
    dependencies: [omp_dep, m_dep],
    cython_args: cython_args,
    c_args: c_args,
    install: true,
    subdir: 'dem_asphalt/_core')
endforeach

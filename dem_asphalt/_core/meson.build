py.install_sources('__init__.py', subdir: 'dem_asphalt/_core')

cython_args = ['-X', 'boundscheck=False', '-X', 'wraparound=False', '-X', 'cdivision=True',
               '-X', 'initializedcheck=False', '-X', 'language_level=3']
c_args = ['-O3', '-fno-math-errno']

foreach ext : ['_binder_film', '_openmp']
  py.extension_module(ext, ext + '.pyx',
    dependencies: [omp_dep, m_dep],
    cython_args: cython_args,
    c_args: c_args,
    install: true,
    subdir: 'dem_asphalt/_core')
endforeach

py.install_sources('__init__.py', subdir: 'dem_asphalt/_core')

cython_args = ['-X', 'boundscheck=False', '-X', 'wraparound=False', '-X', 'cdivision=True',
               '-X', 'initializedcheck=False', '-X', 'language_level=3']
c_args = ['-O3', '-fno-math-errno']

foreach src : ['_binder_film.pyx', '_openmp.pyx', '_hertz_mindlin.pyx', '_neighbours.pyx',
               '_binder_engine.pyx', '_burgers_engine.pyx']
  py.extension_module(src.replace('.pyx', ''), src,
    dependencies: [omp_dep, m_dep],
    cython_args: cython_args,
    c_args: c_args,
    install: true,
    subdir: 'dem_asphalt/_core')
endforeach

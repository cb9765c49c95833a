py.install_sources(
  '__init__.py',
  '__main__.py',
  '_validate.py',
  'units.py',
  'materials.py',
  'viz.py',
  'widgets.py',
  'cli_contact.py',
  'benchmarking.py',
  'mix.py',
  'fracture.py',
  'analysis.py',
  'calibration.py',
  'io.py',
  'progress.py',
  'cli_scenes.py',
  'compare.py',
  'study.py',
  'frames.py',
  'app.py',
  'explore.ipynb',
  subdir: 'dem_asphalt')

# Contact laws: each is a module in contacts/ (its parameters, its NumPy reference and the
# protocol of contacts/protocol.py) and, if the engine runs it, a kernel in _core/ (built by
# _core/meson.build). A new law adds one line to each list (docs/adding_a_contact_law.md).
law_modules = [
  'contacts/binder_film.py',
  'contacts/hertz_mindlin.py',
  'contacts/burgers.py',
  'contacts/linear_spring.py',
]
law_kernels = ['_core/_hertz_mindlin.pyx', '_core/_binder_engine.pyx', '_core/_burgers_engine.pyx',
               '_core/_linear_spring.pyx']

py.install_sources(
  'contacts/__init__.py',
  'contacts/lee_radok.py',
  'contacts/simulate.py',
  'contacts/protocol.py',
  law_modules,
  subdir: 'dem_asphalt/contacts')

py.install_sources(
  'engine/__init__.py',
  'engine/neighbours.py',
  'engine/contact_table.py',
  'engine/simulation.py',
  'engine/state.py',
  'engine/walls.py',
  'engine/context.py',
  'engine/checkpoint.py',
  'engine/fracture_checks.py',
  'engine/threads.py',
  subdir: 'dem_asphalt/engine')

py.install_sources(
  'scenes/__init__.py',
  'scenes/packing.py',
  'scenes/sample.py',
  'scenes/checkpoints.py',
  'scenes/gyratory.py',
  'scenes/creep.py',
  'scenes/cft.py',
  subdir: 'dem_asphalt/scenes')

py.install_sources(
  'benchmarks/__init__.py',
  'benchmarks/pour.py',
  subdir: 'dem_asphalt/benchmarks')

# Tables the library reads at run time live in the top-level data/ folder (the project's shape);
# they are installed inside the package so that a non-editable install finds them too.
install_data(
  '../data/binders/placeholder_binders.json',
  install_dir: py.get_install_dir() / 'dem_asphalt' / 'data' / 'binders')
install_data(
  '../data/gradations/SMA11.json', '../data/gradations/AC11.json',
  '../data/gradations/SMA11S_DE.json',
  install_dir: py.get_install_dir() / 'dem_asphalt' / 'data' / 'gradations')

subdir('_core')

"""The names a scenario's choice fields take. No numpy here: the command line builds its
parser (and answers ``--help``) from these before anything heavy is imported. (Methods
also come from plugins: see `polyform_gui.core.plugins.method_names`.)"""

ESTIMATORS = ("fit", "paper")
GUIDANCES = ("closed-loop", "open-loop")
LOCALIZATION_MODES = ("leader", "cooperative")
MATRICES = ("leader", "paper")
PATHS = ("continuous", "raster")
RADII = ("known", "estimated")
D_READINGS = ("range", "centre")
METHODS = ("least-power", "minimum-time", "cluster-matching", "greedy", "capt")
SOLVERS = ("heap", "exact")
FITS = ("refuse", "shift")
ROTATIONS = ("fixed", "best")
SHAPES = ("polygon", "circle", "line", "column", "wedge", "grid", "points")

"""Run Lafal's batch front end inside a Blender executable:

    blender -b file.blend --python tools/lafal_blender.py -- --text "ayah membaca koran" --out out.blend

Arguments after ``--`` are those of ``python -m addon.batch`` (see its --help). Without --blend, the file Blender
opened is used.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from addon.batch import main  # noqa: E402

argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
code = main(argv)
if code:
    sys.stdout.flush()
    sys.exit(code)

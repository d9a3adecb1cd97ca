from .interface.cli import run

run()

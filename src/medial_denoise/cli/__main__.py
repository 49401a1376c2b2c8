"""Run the command line as ``python -m medial_denoise.cli``."""

from .main import main

__all__ = []

if __name__ == "__main__":
    main(prog_name="medial-denoise")

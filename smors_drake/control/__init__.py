"""The controller: gains and modes, references, the reference (Drake) and compiled laws, the system.

See ``README.md`` here for the ports a new controller or reference provides.
"""

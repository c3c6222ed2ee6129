"""The controller: gains and modes, references, the law (Drake-evaluated; compiled in ``smors_drake.compiled``),
the system.

See ``README.md`` here for the ports a new controller or reference provides.
"""

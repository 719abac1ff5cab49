// The translation unit that compiles the tests' shared precompiled header (BodiesTargets.cmake).

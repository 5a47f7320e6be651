// The unit that builds a test group's precompiled header (tests/CMakeLists.txt); it has no code.

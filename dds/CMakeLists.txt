# The conversions between the generated wire types and the project's own (mocap::wire).
add_subdirectory(wire)

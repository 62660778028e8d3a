# What every program shares whatever it talks to: the command-line, exit-code and signal conventions
# (mocap::program) and the text rules for names from the network (mocap::text).
add_subdirectory(program)
add_subdirectory(text)

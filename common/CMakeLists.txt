# What every program shares whatever it talks to: the text rules for names from the network.
add_subdirectory(text)

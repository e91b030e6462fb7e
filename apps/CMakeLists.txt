# The applications over every library: the plot tool's library, then the vtpipe command.
add_subdirectory(plot)
add_subdirectory(vtpipe)

# Placeholder until the renderer lands: the folder must configure.

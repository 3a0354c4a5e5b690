# Layers, lowest first: a layer links only the ones listed before it (DESIGN.md, Layout).
add_subdirectory(util)
add_subdirectory(geometry)
add_subdirectory(camera)
add_subdirectory(io)
add_subdirectory(face)
add_subdirectory(recon)
add_subdirectory(track)
add_subdirectory(app)

# pipeline/viewer: the assets of the self-contained HTML 3D viewer (`gapf export --format html`):
# the page template and three.js r160 as published on the npm registry (vendor/, MIT licence in
# vendor/LICENSE-three). They are compiled into the library gapf::viewer_assets, so the gapf
# executable needs no files at run time; the page itself fetches nothing.
set(GAPF_VIEWER_ASSETS
  ${CMAKE_CURRENT_SOURCE_DIR}/template/viewer.html
  ${CMAKE_CURRENT_SOURCE_DIR}/vendor/three.module.min.js
  ${CMAKE_CURRENT_SOURCE_DIR}/vendor/OrbitControls.js
  ${CMAKE_CURRENT_SOURCE_DIR}/vendor/LICENSE-three)
set(GAPF_VIEWER_GENERATED ${CMAKE_CURRENT_BINARY_DIR}/viewer_assets.cpp)
add_custom_command(
  OUTPUT ${GAPF_VIEWER_GENERATED}
  COMMAND ${CMAKE_COMMAND} -DOUT=${GAPF_VIEWER_GENERATED} -DASSET_DIR=${CMAKE_CURRENT_SOURCE_DIR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  DEPENDS ${GAPF_VIEWER_ASSETS} ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  COMMENT "Embedding the viewer template and three.js")
add_library(gapf_viewer_assets STATIC ${GAPF_VIEWER_GENERATED})
add_library(gapf::viewer_assets ALIAS gapf_viewer_assets)
target_include_directories(gapf_viewer_assets PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)

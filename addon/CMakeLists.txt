# The installable Blender addon: prefiltered_ibl.zip holding prefiltered_ibl/*.py,
# prefiltered_ibl/blender_manifest.toml, prefiltered_ibl/lib/libibl_c.so (the C ABI library,
# target ibl_c) and lib/libibl_oiio.so beside it (OpenImageIO's module, loaded by libibl_c.so
# only for HDR, TIFF, JPEG and PNG maps: core/src/io/oiio_module.h). The one zip installs
#   on 3.x  as a legacy add-on (Edit > Preferences > Add-ons > Install..., which reads bl_info),
#   on 4.2+ as an Extension (Edit > Preferences > Get Extensions > Install from Disk..., which
#           finds blender_manifest.toml in the zip's single top-level folder).
set(IBL_ADDON_MODULES __init__ balance compat jobs live_link lobes manifest native operators panels paths pipeline
    preview properties
    rotation scene_setup world_source)
list(TRANSFORM IBL_ADDON_MODULES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/prefiltered_ibl/ OUTPUT_VARIABLE IBL_ADDON_PY)
list(TRANSFORM IBL_ADDON_PY APPEND .py)
list(APPEND IBL_ADDON_PY ${CMAKE_CURRENT_SOURCE_DIR}/prefiltered_ibl/blender_manifest.toml)
set(IBL_ADDON_ZIP ${CMAKE_BINARY_DIR}/prefiltered_ibl.zip)
set(_stage ${CMAKE_CURRENT_BINARY_DIR}/stage)

add_custom_command(
  OUTPUT ${IBL_ADDON_ZIP}
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${_stage}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${_stage}/prefiltered_ibl/lib
  COMMAND ${CMAKE_COMMAND} -E copy ${IBL_ADDON_PY} ${_stage}/prefiltered_ibl/
  COMMAND ${CMAKE_COMMAND} -E copy $<TARGET_FILE:ibl_c> ${_stage}/prefiltered_ibl/lib/libibl_c.so
  COMMAND ${CMAKE_COMMAND} -E copy $<TARGET_FILE:ibl_oiio> ${_stage}/prefiltered_ibl/lib/libibl_oiio.so
  COMMAND ${CMAKE_COMMAND} -E rm -f ${IBL_ADDON_ZIP}
  COMMAND ${CMAKE_COMMAND} -E chdir ${_stage} ${CMAKE_COMMAND} -E tar cf ${IBL_ADDON_ZIP} --format=zip prefiltered_ibl
  DEPENDS ${IBL_ADDON_PY} ibl_c ibl_oiio
  COMMENT "Packing the Blender addon ${IBL_ADDON_ZIP}"
  VERBATIM)
add_custom_target(addon_zip ALL DEPENDS ${IBL_ADDON_ZIP})
set(IBL_ADDON_ZIP ${IBL_ADDON_ZIP} PARENT_SCOPE)

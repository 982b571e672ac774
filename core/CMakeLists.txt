# ibl_core: the library. No Blender, no printing, no exit: errors are thrown as ibl::Error
# and caught at the C ABI and in the CLI. The layers (core/README.md), bottom up; a folder
# uses only the folders listed before it.
set(IBL_CORE_BASE      base/error.cpp base/memory_budget.cpp base/progress.cpp)
set(IBL_CORE_SPHERE    sphere/convention.cpp sphere/envmap.cpp sphere/equirect.cpp sphere/frame.cpp
                       sphere/rng.cpp sphere/sampling.cpp sphere/sequence.cpp sphere/env_sampler.cpp
                       sphere/stats.cpp sphere/ggx.cpp sphere/bspline_map.cpp sphere/map_reader.cpp
                       sphere/cap_moment.cpp)
set(IBL_CORE_IO        io/atomic_file.cpp io/image_io.cpp io/exr_file.cpp io/png_file.cpp io/oiio_module_loader.cpp
                       io/png_precheck.cpp io/exr_precheck.cpp io/content_hash.cpp io/input_file.cpp io/map_storage.cpp)
set(IBL_CORE_PREFILTER prefilter/lobe.cpp prefilter/ggx_kernel.cpp prefilter/dfg.cpp prefilter/zonal.cpp prefilter/fft.cpp prefilter/sh.cpp
                       prefilter/sh_project.cpp prefilter/sh_render.cpp
                       prefilter/exact.cpp prefilter/check_reference.cpp prefilter/kernel_power.cpp prefilter/pyramid.cpp prefilter/spots.cpp
                       prefilter/sampled.cpp prefilter/probe_set.cpp prefilter/readback_model.cpp prefilter/prefilter.cpp prefilter/prefilter_set.cpp)
set(IBL_CORE_LIGHT     light/sun_grid.cpp light/sun_background.cpp light/sun_regions.cpp
                       light/sun_fill.cpp light/disk_fit.cpp light/sun.cpp light/median_cut.cpp
                       light/hybrid.cpp light/occlusion.cpp light/shadow_catcher.cpp light/sky.cpp)
set(IBL_CORE_RENDER    render/display.cpp render/scene.cpp render/scene_file.cpp render/shape.cpp
                       render/mesh.cpp
                       render/mandelbulb.cpp render/footprint.cpp render/principled.cpp render/sphere_occluders.cpp render/tracer.cpp
                       render/reference_tracer.cpp)
set(IBL_CORE_EXPORT    export/pov_export.cpp export/blender_export.cpp)

set(IBL_CORE_SOURCES)
foreach(layer BASE SPHERE IO PREFILTER LIGHT RENDER EXPORT)
  foreach(src IN LISTS IBL_CORE_${layer})
    list(APPEND IBL_CORE_SOURCES src/${src})
  endforeach()
endforeach()

# A text file of src/ embedded at build time: cmake/embed_text.cmake writes a source into the
# build folder that defines `std::string_view ibl::FUNCTION()` (declared in HEADER, beside the
# text) returning the file's bytes; it is written again whenever the text or the script changes.
# The generated source is appended to the list named by `sources_var`.
function(ibl_embed_text sources_var text header function)
  get_filename_component(name "${text}" NAME_WE)
  set(input "${CMAKE_CURRENT_SOURCE_DIR}/src/${text}")
  set(output "${CMAKE_CURRENT_BINARY_DIR}/generated/${name}.cpp")
  set(script "${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_text.cmake")
  add_custom_command(
    OUTPUT "${output}"
    COMMAND "${CMAKE_COMMAND}" "-DINPUT=${input}" "-DOUTPUT=${output}" "-DHEADER=${header}"
            -DNAMESPACE=ibl "-DFUNCTION=${function}" -P "${script}"
    DEPENDS "${input}" "${script}"
    COMMENT "Embedding core/src/${text}"
    VERBATIM)
  set(${sources_var} ${${sources_var}} "${output}" PARENT_SCOPE)
endfunction()
# The Blender exporter's script body (export/blender_scene_template.h).
ibl_embed_text(IBL_CORE_SOURCES export/blender_scene_template.py export/blender_scene_template.h
               blender_scene_template)

add_library(ibl_core STATIC ${IBL_CORE_SOURCES})
# Public headers (include/ibl/) are what the CLI, the C ABI, the benchmarks and a library user
# need; internal headers sit beside their sources and are included as "layer/name.h".
target_include_directories(ibl_core
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# Imath is public: Vec3 and Rgb (include/ibl/types.h) are Imath types.
# zlib: the PNG pre-check inflates image data before libpng would (io/png_precheck.h).
# zlib also compresses the PNGs written (io/png_file.h). OpenEXR reads and writes EXR
# (io/exr_file.h); OpenImageIO is not linked: it is the module below, loaded on first use.
find_package(ZLIB REQUIRED)
target_link_libraries(ibl_core
  PUBLIC Imath::Imath
  PRIVATE OpenEXR::OpenEXR TBB::tbb nlohmann_json::nlohmann_json ZLIB::ZLIB ${CMAKE_DL_LIBS})

# libibl_oiio.so: OpenImageIO's readers (HDR, TIFF, JPEG, PNG) and the .hdr writer behind a C
# table (io/oiio_module.h), dlopen'ed by the core when such a file is met, so that the 262
# libraries OpenImageIO links are loaded only then. The core looks for it beside its own
# binary, then at the path it is built at (IBL_OIIO_MODULE_BUILD_PATH).
add_library(ibl_oiio MODULE src/io/oiio_module.cpp src/io/fd_write_proxy.cpp)
target_link_libraries(ibl_oiio PRIVATE OpenImageIO::OpenImageIO)
set_target_properties(ibl_oiio PROPERTIES
  OUTPUT_NAME ibl_oiio
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
target_link_options(ibl_oiio PRIVATE "LINKER:--no-undefined")
add_dependencies(ibl_core ibl_oiio)
# Under the sanitizers, OpenImageIO is also linked at start-up (as before the module), so that
# its libraries' thread-local storage is static: dlopen'ed, some start threads in their
# constructors (OpenBLAS, log4cplus, via OpenCV) whose lazily updated TLS vectors
# LeakSanitizer's exit-time scan read stale and crashed on, now and then ("Tracer caught
# signal 11", CI, `ibl info rgba8.png`). The module is still dlopen'ed; it finds them loaded.
# Release builds, which users run and which test the lazy loading, are unchanged.
if(IBL_SANITIZE)
  target_link_libraries(ibl_core INTERFACE "-Wl,--push-state,--no-as-needed" OpenImageIO::OpenImageIO
                        "-Wl,--pop-state")
endif()
target_compile_definitions(ibl_core PRIVATE IBL_OIIO_MODULE_BUILD_PATH="$<TARGET_FILE:ibl_oiio>"
                                            IBL_BUILD_TREE="${CMAKE_BINARY_DIR}")
target_compile_definitions(ibl_core PUBLIC IBL_VERSION_STRING="${PROJECT_VERSION}")

# The internal headers, for the unit tests and the benchmarks of internals only.
add_library(ibl_core_internal INTERFACE)
target_include_directories(ibl_core_internal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(ibl_core_internal INTERFACE ibl_core)

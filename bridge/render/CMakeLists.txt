# jointsynth::bridge::render — OSMesa off-screen rendering, FreeType captions, MP4/GIF/PNG writers, PLplot plots.
jointsynth_add_room(
  SOURCES
    caption.cc
    plot.cc
    plot_draw.cc
    renderer.cc
    shared_library.cc
    video_writer.cc
  PUBLIC jointsynth::voxel::support jointsynth::voxel::geometry jointsynth::voxel::imaging
  PRIVATE GIF::GIF PkgConfig::PLPLOT Freetype::Freetype ${CMAKE_DL_LIBS})

# OSMesa and FFmpeg are loaded on first use (shared_library.h), not linked: compiled against their
# headers, named by the SONAME of the library pkg-config found (read here with objdump).
function(jointsynth_soname out_var pkg)
  list(GET ${pkg}_LINK_LIBRARIES 0 library)
  execute_process(COMMAND "${CMAKE_OBJDUMP}" -p "${library}" OUTPUT_VARIABLE dump RESULT_VARIABLE rc ERROR_QUIET)
  string(REGEX MATCH "SONAME +([^ \n]+)" matched "${dump}")
  if(NOT rc EQUAL 0 OR NOT CMAKE_MATCH_1)
    message(FATAL_ERROR "cannot read the SONAME of ${library} (${pkg}) with ${CMAKE_OBJDUMP}")
  endif()
  set(${out_var} "${CMAKE_MATCH_1}" PARENT_SCOPE)
endfunction()
foreach(pkg OSMESA LIBAVFORMAT LIBAVCODEC LIBSWSCALE LIBAVUTIL)
  jointsynth_soname(soname_${pkg} ${pkg})
  target_include_directories(jointsynth_bridge_render SYSTEM PRIVATE
    $<TARGET_PROPERTY:PkgConfig::${pkg},INTERFACE_INCLUDE_DIRECTORIES>)
  target_compile_options(jointsynth_bridge_render PRIVATE $<TARGET_PROPERTY:PkgConfig::${pkg},INTERFACE_COMPILE_OPTIONS>)
endforeach()
message(STATUS "jointsynth: loaded on first use: ${soname_OSMESA} ${soname_LIBAVFORMAT} ${soname_LIBAVCODEC} "
               "${soname_LIBSWSCALE} ${soname_LIBAVUTIL}")
target_compile_definitions(jointsynth_bridge_render PRIVATE
  JOINTSYNTH_OSMESA_SONAME="${soname_OSMESA}"
  JOINTSYNTH_AVFORMAT_SONAME="${soname_LIBAVFORMAT}"
  JOINTSYNTH_AVCODEC_SONAME="${soname_LIBAVCODEC}"
  JOINTSYNTH_SWSCALE_SONAME="${soname_LIBSWSCALE}"
  JOINTSYNTH_AVUTIL_SONAME="${soname_LIBAVUTIL}")
target_compile_definitions(jointsynth_bridge_render PRIVATE
  JOINTSYNTH_DEFAULT_CAPTION_FONT="${JOINTSYNTH_CAPTION_FONT}")

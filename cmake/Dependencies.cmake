# Every dependency is a Debian package; a missing one is a configure error naming it.
# tools/install_deps.sh installs all of them.
find_package(PkgConfig QUIET)
if(NOT PKG_CONFIG_FOUND)
  message(FATAL_ERROR "pkg-config not found: apt-get install pkg-config (or run tools/install_deps.sh)")
endif()

macro(jointsynth_require found package)
  if(NOT ${found})
    message(FATAL_ERROR "Missing dependency: install the Debian package '${package}' (tools/install_deps.sh installs everything)")
  endif()
endmacro()

find_package(Threads REQUIRED)
find_package(Eigen3 3.3 QUIET NO_MODULE)
jointsynth_require(Eigen3_FOUND libeigen3-dev)

# Bullet: the double-precision build. Its pkg-config file adds -DBT_USE_DOUBLE_PRECISION, which must
# match the libraries or the program crashes at run time (bridge/ checks btIsDoublePrecision()).
pkg_check_modules(BULLET64 QUIET IMPORTED_TARGET bullet-float64)
jointsynth_require(BULLET64_FOUND libbullet-dev)

find_package(fcl 0.7 QUIET)
jointsynth_require(fcl_FOUND libfcl-dev)
pkg_check_modules(CCD QUIET IMPORTED_TARGET ccd)
jointsynth_require(CCD_FOUND libccd-dev)

# OSMesa provides every gl* symbol; never link -lGL in front of it.
pkg_check_modules(OSMESA QUIET IMPORTED_TARGET osmesa)
jointsynth_require(OSMESA_FOUND libosmesa6-dev)

find_package(PNG QUIET)
jointsynth_require(PNG_FOUND libpng-dev)
find_package(ZLIB QUIET)
jointsynth_require(ZLIB_FOUND zlib1g-dev)

# ITK 5.2: volume IO (NIfTI, NRRD, MetaImage, DICOM through GDCM). Used only by voxel/imaging/volume_io.cc
# and linked PRIVATE to jointsynth_voxel. UseITK.cmake is not included (it adds include directories
# to every target); volume_io.cc registers the IO factories itself.
find_package(ITK 5.2 QUIET COMPONENTS ITKCommon ITKIOImageBase ITKIONIFTI ITKIOMeta ITKIONRRD ITKIOGDCM ITKGDCM)
jointsynth_require(ITK_FOUND libinsighttoolkit5-dev)

find_package(CLI11 CONFIG QUIET)
jointsynth_require(CLI11_FOUND libcli11-dev)

# Animation and plots (bridge/render/video_writer.cc, bridge/render/plot.cc): MP4 through libavcodec's libx264,
# animated GIF through giflib, plots through PLplot's svg and cairo (pngcairo) drivers.
pkg_check_modules(LIBAVCODEC QUIET IMPORTED_TARGET libavcodec)
jointsynth_require(LIBAVCODEC_FOUND libavcodec-dev)
pkg_check_modules(LIBAVFORMAT QUIET IMPORTED_TARGET libavformat)
jointsynth_require(LIBAVFORMAT_FOUND libavformat-dev)
pkg_check_modules(LIBAVUTIL QUIET IMPORTED_TARGET libavutil)
jointsynth_require(LIBAVUTIL_FOUND libavutil-dev)
pkg_check_modules(LIBSWSCALE QUIET IMPORTED_TARGET libswscale)
jointsynth_require(LIBSWSCALE_FOUND libswscale-dev)
find_package(GIF QUIET)
jointsynth_require(GIF_FOUND libgif-dev)
pkg_check_modules(PLPLOT QUIET IMPORTED_TARGET plplot)
jointsynth_require(PLPLOT_FOUND "libplplot-dev plplot-driver-cairo")
# The animation's caption (bridge/render/caption.cc): DejaVu Sans Mono through FreeType.
find_package(Freetype QUIET)
jointsynth_require(FREETYPE_FOUND libfreetype-dev)
set(JOINTSYNTH_CAPTION_FONT "/usr/share/fonts/truetype/dejavu/DejaVuSansMono.ttf" CACHE FILEPATH
    "The caption font (the JOINTSYNTH_CAPTION_FONT environment variable overrides it at run time)")
if(EXISTS "${JOINTSYNTH_CAPTION_FONT}")
  set(_jointsynth_font_found TRUE)
else()
  set(_jointsynth_font_found FALSE)
endif()
jointsynth_require(_jointsynth_font_found fonts-dejavu-core)

find_package(tomlplusplus QUIET)
jointsynth_require(tomlplusplus_FOUND libtomlplusplus-dev)
find_package(nlohmann_json 3 QUIET)
jointsynth_require(nlohmann_json_FOUND nlohmann-json3-dev)

if(JOINTSYNTH_BUILD_TESTS)
  find_package(GTest QUIET)
  jointsynth_require(GTest_FOUND libgtest-dev)
endif()
if(JOINTSYNTH_BUILD_BENCHMARKS)
  find_package(benchmark QUIET)
  jointsynth_require(benchmark_FOUND libbenchmark-dev)
endif()

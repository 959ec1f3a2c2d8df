# sketch: the stroke data model, SVG and JSON input/output, normalisation,
# the Cairo raster, and tracing PNG scans and PNG or JPEG photos into
# strokes. Depends on body for BodyPart only.
add_library(mannequin_sketch STATIC
  stroke.cpp xml_reader.cpp svg_geometry.cpp svg_reader.cpp svg_writer.cpp sketch_json.cpp
  sketch_file.cpp raster.cpp trace_image.cpp trace_jpeg.cpp trace.cpp)
add_library(mannequin::sketch ALIAS mannequin_sketch)
target_link_libraries(mannequin_sketch
  PUBLIC mannequin::body nlohmann_json::nlohmann_json
  PRIVATE PkgConfig::CAIRO JPEG::JPEG PkgConfig::EXIF)

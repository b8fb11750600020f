# rafOptions.h from the project's options table (Python/raf/options.json, the one place the
# limits and encodings are written): constexpr values for the C++ libraries. Re-run when the
# table changes.
set(raf_options_json "${PROJECT_SOURCE_DIR}/Python/raf/options.json")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${raf_options_json}")
file(READ "${raf_options_json}" raf_options)

string(JSON RAF_MIN_BINS GET "${raf_options}" limits bins min)
string(JSON RAF_MAX_BINS GET "${raf_options}" limits bins max)
string(JSON RAF_MIN_IMAGE_SIDE GET "${raf_options}" limits image_side min)
string(JSON RAF_MAX_IMAGE_SIDE GET "${raf_options}" limits image_side max)
string(JSON RAF_MIN_DEPTH_LAYERS GET "${raf_options}" limits depth_layers min)
string(JSON RAF_MAX_DEPTH_LAYERS GET "${raf_options}" limits depth_layers max)
string(JSON RAF_MAX_OUTPUT_BYTES GET "${raf_options}" limits output_bytes max)
string(JSON RAF_MAX_STORE_SIDE GET "${raf_options}" limits store_side max)
string(JSON RAF_MAX_STORE_VALUES GET "${raf_options}" limits store_values max)
string(JSON RAF_MAX_JSON_BYTES GET "${raf_options}" limits json_bytes max)
string(JSON RAF_MAX_JSON_DEPTH GET "${raf_options}" limits json_depth max)
string(JSON RAF_DEFAULT_ENCODING GET "${raf_options}" encodings default)
string(JSON raf_encoding_count LENGTH "${raf_options}" encodings names)
set(RAF_ENCODING_NAMES "")
math(EXPR raf_last "${raf_encoding_count} - 1")
foreach (i RANGE ${raf_last})
  string(JSON raf_name GET "${raf_options}" encodings names ${i})
  string(APPEND RAF_ENCODING_NAMES "\"${raf_name}\", ")
endforeach ()

set(raf_options_dir "${CMAKE_CURRENT_BINARY_DIR}/generated")
configure_file("${CMAKE_CURRENT_LIST_DIR}/rafOptions.h.in" "${raf_options_dir}/rafOptions.h" @ONLY)

# rafOptionsTable.h: the whole table as text, for the readers that loop over its keys (the
# in-situ configuration, Adaptor/src/rafInsituKeys.cxx). A raw string literal: the table holds
# no ")raf_options_json" to end it early.
set(RAF_OPTIONS_JSON "${raf_options}")
configure_file("${CMAKE_CURRENT_LIST_DIR}/rafOptionsTable.h.in" "${raf_options_dir}/rafOptionsTable.h"
  @ONLY)

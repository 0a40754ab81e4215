# cmake -P helper: writes one embedded kernel as a C++ source file (see AquavisEmbed.cmake).
if(KIND STREQUAL "spirv")
  file(READ ${INPUT} hex HEX)
  string(LENGTH "${hex}" nhex)
  math(EXPR rem "${nhex} % 8")
  if(NOT rem EQUAL 0)
    message(FATAL_ERROR "${INPUT}: SPIR-V size is not a multiple of 4 bytes")
  endif()
  # SPIR-V words are little-endian on disk: turn each 8-hex-digit group into 0xWWWWWWWW.
  string(REGEX REPLACE "([0-9a-f][0-9a-f])([0-9a-f][0-9a-f])([0-9a-f][0-9a-f])([0-9a-f][0-9a-f])"
         "0x\\4\\3\\2\\1u," words "${hex}")
  file(WRITE ${OUTPUT} "// Generated from ${INPUT}\n#include <cstdint>\n#include <span>\n"
       "namespace aquavis::kernels::detail {\nstatic const std::uint32_t words_${NAME}[] = {${words}};\n"
       "std::span<const std::uint32_t> spirv_blob_${NAME}() { return words_${NAME}; }\n}\n")
elseif(KIND STREQUAL "opencl")
  file(STRINGS ${INPUT} lines)
  set(text "")
  file(READ ${INPUT} body)
  # Resolve #include "x.h" against kernels/common so the runtime build needs no files.
  string(REGEX MATCHALL "#include \"[^\"]+\"" includes "${body}")
  foreach(inc IN LISTS includes)
    string(REGEX REPLACE "#include \"([^\"]+)\"" "\\1" header "${inc}")
    file(READ ${INCLUDE_DIR}/${header} header_text)
    string(REPLACE "${inc}" "${header_text}" body "${body}")
  endforeach()
  file(WRITE ${OUTPUT} "// Generated from ${INPUT}\n#include <string_view>\n"
       "namespace aquavis::kernels::detail {\nstatic const char text_${NAME}[] = R\"AQVCL(${body})AQVCL\";\n"
       "std::string_view opencl_source_${NAME}() { return text_${NAME}; }\n}\n")
else()
  message(FATAL_ERROR "embed_file.cmake: unknown KIND '${KIND}'")
endif()

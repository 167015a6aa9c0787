# Writes OUT, a C++ source defining `const char* const NAME` (in namespace NAMESPACE) as the text of
# IN, so a file such as the live page is compiled into the binary:
# cmake -DIN=… -DOUT=… -DNAMESPACE=… -DNAME=… [-DPARTS=a.js;b.js] -P this.
# Each file of PARTS takes the place of the comment /*{{FILENAME}}*/ in IN (so two pages share
# one copy of their code); IN must hold that comment.
file(READ "${IN}" text)
foreach(part ${PARTS})
  get_filename_component(part_name "${part}" NAME)
  set(placeholder "/*{{${part_name}}}*/")
  string(FIND "${text}" "${placeholder}" part_at)
  if(part_at EQUAL -1)
    message(FATAL_ERROR "${IN} has no ${placeholder} for ${part}")
  endif()
  file(READ "${part}" part_text)
  string(REPLACE "${placeholder}" "${part_text}" text "${text}")
endforeach()
set(delimiter "gaitlab_text")
string(FIND "${text}" ")${delimiter}\"" clash)
if(NOT clash EQUAL -1)
  message(FATAL_ERROR "${IN} contains the raw-string delimiter )${delimiter}\"")
endif()
# Raw strings of at most 8 KiB each, concatenated by the compiler (some compilers limit one literal).
string(LENGTH "${text}" length)
set(pieces "")
set(at 0)
while(at LESS length)
  string(SUBSTRING "${text}" ${at} 8192 piece)
  string(APPEND pieces "R\"${delimiter}(${piece})${delimiter}\"\n")
  math(EXPR at "${at} + 8192")
endwhile()
file(WRITE "${OUT}.tmp" "// Generated from ${IN} by cmake/embed_text.cmake; do not edit.\nnamespace ${NAMESPACE} {\nextern const char* const ${NAME};\nconst char* const ${NAME} =\n${pieces};\n}  // namespace ${NAMESPACE}\n")
file(COPY_FILE "${OUT}.tmp" "${OUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUT}.tmp")

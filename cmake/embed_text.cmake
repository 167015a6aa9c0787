# Writes OUT, a C++ source defining `const char* const NAME` (in namespace NAMESPACE) as the text of
# IN, so a file such as the live page is compiled into the binary:
# cmake -DIN=… -DOUT=… -DNAMESPACE=… -DNAME=… -P this.
file(READ "${IN}" text)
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

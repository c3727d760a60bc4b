# The README's parameter table must be the one the registry prints (sph-headless
# --params-markdown). Run with -DHEADLESS=<exe> -DREADME=<README.md>.
execute_process(COMMAND ${HEADLESS} --params-markdown OUTPUT_VARIABLE expected RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "sph-headless --params-markdown failed: ${rc}")
endif()
file(READ ${README} readme)
string(FIND "${readme}" "<!-- params:begin -->\n" begin)
string(FIND "${readme}" "<!-- params:end -->" end)
if(begin EQUAL -1 OR end EQUAL -1)
  message(FATAL_ERROR "README.md lacks the <!-- params:begin/end --> markers")
endif()
math(EXPR begin "${begin} + 23")
math(EXPR len "${end} - ${begin}")
string(SUBSTRING "${readme}" ${begin} ${len} actual)
if(NOT actual STREQUAL expected)
  message(FATAL_ERROR "README parameter table is out of date; regenerate it with\n"
                      "  sph-headless --params-markdown\nexpected:\n${expected}\nactual:\n${actual}")
endif()

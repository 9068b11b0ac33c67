# write_if_changed(<file> <text>): writes the text only when the file's content differs, so
# that a build whose inputs did not change recompiles nothing.
function(write_if_changed file text)
  if(EXISTS "${file}")
    file(READ "${file}" old)
    if(old STREQUAL text)
      return()
    endif()
  endif()
  file(WRITE "${file}" "${text}")
endfunction()

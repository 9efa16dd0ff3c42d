# modalbench_embed_text(<out_var> <input> <function> <header>): a C++ source,
# generated at build time by EmbedText.cmake, defining `std::string_view
# <function>()` (declared in <header>) that returns the text of <input>, so
# that a file of the source tree is compiled in; its path goes in <out_var>.
function(modalbench_embed_text out_var input function header)
  get_filename_component(stem "${input}" NAME_WE)
  set(output ${CMAKE_CURRENT_BINARY_DIR}/embedded_${stem}.cc)
  add_custom_command(
    OUTPUT ${output}
    COMMAND ${CMAKE_COMMAND} -DINPUT=${input} -DOUTPUT=${output} -DFUNCTION=${function}
            -DHEADER=${header} -P ${PROJECT_SOURCE_DIR}/cmake/EmbedText.cmake
    DEPENDS ${input} ${PROJECT_SOURCE_DIR}/cmake/EmbedText.cmake
    COMMENT "Embedding ${input}"
    VERBATIM)
  set(${out_var} ${output} PARENT_SCOPE)
endfunction()

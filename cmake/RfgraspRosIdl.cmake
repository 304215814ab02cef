# rfgrasp_ros_idl(<target> IDL_ROOT <dir> MESSAGES <pkg>/msg/<Name>... [INCLUDE_ROOTS <dir>...])
#
# ROS 2 message types from IDL, with no ROS 2 install: fastddsgen -typeros2 (which names the
# types <pkg>::msg::dds_::<Name>_, as ROS 2's rmw does) turns IDL_ROOT/<pkg>/msg/<Name>.idl into
# C++ under the build tree's generated/<pkg>/msg (never committed), compiled as the static
# library <target>, whose users include "<pkg>/msg/<Name>PubSubTypes.h". The IDL include one
# another as "<pkg>/msg/<Name>.idl", resolved against IDL_ROOT and INCLUDE_ROOTS. The caller
# finds fastcdr and fastrtps.
function(rfgrasp_ros_idl target)
  cmake_parse_arguments(ARG "" "IDL_ROOT" "MESSAGES;INCLUDE_ROOTS" ${ARGN})
  find_program(FASTDDSGEN fastddsgen REQUIRED)
  set(gen_root ${CMAKE_CURRENT_BINARY_DIR}/generated)
  set(includes -I ${ARG_IDL_ROOT})
  foreach(root IN LISTS ARG_INCLUDE_ROOTS)
    list(APPEND includes -I ${root})
  endforeach()
  set(gen_files "")
  foreach(m IN LISTS ARG_MESSAGES)
    get_filename_component(dir ${m} DIRECTORY)
    get_filename_component(name ${m} NAME)
    set(out ${gen_root}/${dir})
    set(files ${out}/${name}.cxx ${out}/${name}.h ${out}/${name}PubSubTypes.cxx
              ${out}/${name}PubSubTypes.h)
    add_custom_command(
      OUTPUT ${files}
      COMMAND ${CMAKE_COMMAND} -E make_directory ${out}
      COMMAND ${FASTDDSGEN} -typeros2 -replace -cs ${includes} -d ${out} ${ARG_IDL_ROOT}/${m}.idl
      DEPENDS ${ARG_IDL_ROOT}/${m}.idl
      COMMENT "fastddsgen: ${m}"
      VERBATIM)
    list(APPEND gen_files ${files})
  endforeach()
  add_library(${target} STATIC ${gen_files})
  target_include_directories(${target} SYSTEM PUBLIC ${gen_root})
  target_compile_options(${target} PRIVATE -w)  # generated code: its warnings are not ours
  target_link_libraries(${target} PUBLIC fastrtps fastcdr)
endfunction()

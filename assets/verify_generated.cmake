# Checks generated build artifacts against the SHA-256 hashes committed in
# assets/generated.sha256, so that a machine whose build generates other bytes
# stops at build time with one line per file instead of letting a later test
# report "regressed" metrics.
#
#   cmake -DROOT=<build>/assets -DHASHES=<src>/assets/generated.sha256
#         -DGROUP=avatars -DFILES="avatars/amara/amara.gltf|..." [-DSTAMP=file]
#         [-DUPDATE=ON] -P verify_generated.cmake
#
# FILES are paths relative to ROOT, separated by '|'. GROUP is the first path component every
# file of this check starts with; the hash file's entries in that group must be
# exactly FILES (a file generated but not listed, or listed but not generated,
# is an error too). With UPDATE=ON the group's entries are rewritten from the
# files on disk instead (assets/README.md, "Reproducibility"). On success
# STAMP, if given, is written (the build's proof that the check passed).
#
# Hash file format: one "<sha256 hex>  <path>" line per file (as sha256sum
# prints it), sorted by path; lines starting with '#' are comments.
cmake_minimum_required(VERSION 3.22)

foreach(v ROOT HASHES GROUP FILES)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "verify_generated.cmake: -D${v}=... is required")
  endif()
endforeach()

string(REPLACE "|" ";" FILES "${FILES}")
set(header "")
set(known_paths "")
if(EXISTS "${HASHES}")
  file(STRINGS "${HASHES}" lines)
  foreach(line IN LISTS lines)
    if(line MATCHES "^#")
      string(APPEND header "${line}\n")
    elseif(line MATCHES "^([0-9a-f]+)  (.+)$")
      set(path "${CMAKE_MATCH_2}")
      set("expected_${path}" "${CMAKE_MATCH_1}")
      list(APPEND known_paths "${path}")
    elseif(NOT line STREQUAL "")
      message(FATAL_ERROR "${HASHES}: malformed line '${line}' (want '<sha256>  <path>')")
    endif()
  endforeach()
elseif(NOT UPDATE)
  message(FATAL_ERROR "${HASHES}: missing (make it with the update_asset_hashes target)")
endif()

set(problems 0)
foreach(f IN LISTS FILES)
  if(NOT f MATCHES "^${GROUP}/")
    message(FATAL_ERROR "verify_generated.cmake: ${f} is not in group ${GROUP}")
  endif()
  if(NOT EXISTS "${ROOT}/${f}")
    message(NOTICE "avatar-eval: ${ROOT}/${f}: not generated (listed in ${HASHES})")
    math(EXPR problems "${problems} + 1")
    continue()
  endif()
  file(SHA256 "${ROOT}/${f}" actual)
  set("actual_${f}" "${actual}")
  if(UPDATE)
    continue()
  endif()
  if(NOT DEFINED "expected_${f}")
    message(NOTICE "avatar-eval: ${ROOT}/${f}: sha256 ${actual}, not listed in ${HASHES}")
    math(EXPR problems "${problems} + 1")
  elseif(NOT actual STREQUAL "${expected_${f}}")
    message(NOTICE "avatar-eval: ${ROOT}/${f}: sha256 ${actual}, expected ${expected_${f}} (${HASHES})")
    math(EXPR problems "${problems} + 1")
  endif()
endforeach()
if(NOT UPDATE)
  foreach(p IN LISTS known_paths)
    if(p MATCHES "^${GROUP}/" AND NOT p IN_LIST FILES)
      message(NOTICE "avatar-eval: ${p}: listed in ${HASHES} but no longer generated")
      math(EXPR problems "${problems} + 1")
    endif()
  endforeach()
endif()

if(problems GREATER 0)
  message(FATAL_ERROR
    "avatar-eval: ${problems} generated file(s) of '${GROUP}' differ from ${HASHES}: this "
    "machine generates other bytes than the commit was made with. If the generator was changed "
    "on purpose, run `cmake --build <build> --target update_asset_hashes` and commit the file.")
endif()

if(UPDATE)
  # Keep the other groups' entries, replace this group's.
  set(entries "")
  foreach(p IN LISTS known_paths)
    if(NOT p MATCHES "^${GROUP}/")
      list(APPEND entries "${expected_${p}}  ${p}")
    endif()
  endforeach()
  foreach(f IN LISTS FILES)
    list(APPEND entries "${actual_${f}}  ${f}")
  endforeach()
  # Sort by path (the hash is a fixed 64 characters wide).
  set(keyed "")
  foreach(e IN LISTS entries)
    string(SUBSTRING "${e}" 66 -1 path)
    list(APPEND keyed "${path}\t${e}")
  endforeach()
  list(SORT keyed)
  if(header STREQUAL "")
    string(CONCAT header
      "# SHA-256 of every generated build artifact that tests and baselines depend on,\n"
      "# checked by the build (assets/verify_generated.cmake). Rewrite it with\n"
      "# `cmake --build <build> --target update_asset_hashes` after changing a generator.\n")
  endif()
  set(text "${header}")
  foreach(k IN LISTS keyed)
    string(REGEX REPLACE "^[^\t]*\t" "" e "${k}")
    string(APPEND text "${e}\n")
  endforeach()
  file(WRITE "${HASHES}" "${text}")
  list(LENGTH FILES n)
  message(NOTICE "avatar-eval: ${HASHES}: ${n} entries of '${GROUP}' written")
endif()

if(DEFINED STAMP AND NOT UPDATE)
  file(WRITE "${STAMP}" "verified against ${HASHES}\n")
endif()

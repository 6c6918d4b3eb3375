# cmake -DROOT=<repository> -DFILES_BARS=<|-list relative to ROOT> -DEXTRA=<text> -DTEMPLATE=<.cpp.in>
#       -DOUTPUT=<.cpp> -P hash_sources.cmake
# Writes OUTPUT from TEMPLATE with PITWALL_LAP_SOLVER_REVISION set to the SHA-256 of, per file in
# sorted order, its path relative to ROOT and the SHA-256 of its contents, then EXTRA. Paths are
# relative so that every checkout of the same sources has the same revision. OUTPUT is rewritten
# only when the revision changes (configure_file), so an unchanged revision recompiles nothing.
string(REPLACE "|" ";" FILES "${FILES_BARS}")
list(SORT FILES)
set(manifest "")
foreach(file IN LISTS FILES)
  file(SHA256 "${ROOT}/${file}" digest)
  string(APPEND manifest "${file} ${digest}\n")
endforeach()
string(APPEND manifest "${EXTRA}\n")
string(SHA256 PITWALL_LAP_SOLVER_REVISION "${manifest}")
configure_file("${TEMPLATE}" "${OUTPUT}" @ONLY)

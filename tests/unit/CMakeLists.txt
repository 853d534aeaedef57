# SPDX-License-Identifier: MIT
earshot_add_doctest(NAME unit_qp SOURCES test_qp.cpp LIBS earshot_core EMBEDDED)
# The oracle sweep is 1.7 M instances: optimise it even in Debug so ctest stays quick.
set_source_files_properties(test_qp.cpp PROPERTIES COMPILE_OPTIONS "-O2")
earshot_add_doctest(NAME unit_barrier SOURCES test_barrier.cpp LIBS earshot_core EMBEDDED)
earshot_add_doctest(NAME unit_math SOURCES test_math.cpp LIBS earshot_core EMBEDDED)

# Code_Saturne 6.0 user script of the vbm case: compile and link the user sources against
# libvbm. The flags are set unconditionally: the stock template sets them only when no XML
# setup is used, and they would be ignored with ours. VBM_INCLUDE and VBM_LIB (set by run.sh)
# are the folders of vbm.h and libvbm.so; a -L folder outside the system ones becomes an rpath.

import os


def domain_prepare_data_add(domain):
    return


def domain_copy_results_add(domain):
    return


def define_domain_parameters(domain):
    include = os.environ["VBM_INCLUDE"]
    lib = os.environ["VBM_LIB"]
    domain.compile_cflags = "-I" + include
    domain.compile_libs = "-L" + lib + " -lvbm"
    return

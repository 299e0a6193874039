# Included by ns-2's Makefile (patches/0003) when the MiNT build passes
# MINT_MK=<this file>, MINT_ROOT=<repo>, MINT_OBJ_DIR=<dir> and
# MINT_LIBS=<our static libraries>. Compiles the ns-facing ns2-mint sources
# as C++17 against ns's headers and defines, links them and our libraries
# into ns, and embeds the MiNT Tcl library after ns-lib.tcl.

MINT_NS_SRC := $(wildcard $(MINT_ROOT)/ns2-mint/ns/*.cc)
MINT_NS_OBJ := $(patsubst $(MINT_ROOT)/ns2-mint/ns/%.cc,$(MINT_OBJ_DIR)/%.o,$(MINT_NS_SRC))
# ns's Makefile tracks no header dependencies; ours are listed here.
MINT_NS_HDR := $(wildcard $(MINT_ROOT)/ns2-mint/*.hpp $(MINT_ROOT)/ns2-mint/ns/*.hpp $(MINT_ROOT)/radio/*.hpp $(MINT_ROOT)/mobility-agent/*.hpp $(MINT_ROOT)/common/mint/*.hpp $(MINT_ROOT)/view/*.hpp) \
	common/mobilenode.h
MINT_TCL_LIB := $(MINT_ROOT)/tcl/mint.tcl $(filter-out $(MINT_ROOT)/tcl/mint.tcl,$(sort $(wildcard $(MINT_ROOT)/tcl/*.tcl)))
MINT_SYS_LIBS := $(shell pkg-config --libs opencv4 yaml-cpp libzmq libserialport protobuf cpp-httplib) -lpthread

# ns headers are C++98-era: include them as system headers so our warnings
# stay about our code.
MINT_CXX := g++ -std=c++17 -O2 -g -Wall -Wextra -Wno-register -Wno-deprecated-declarations \
	$(DEFINE) -DUSE_INTERP_RESULT $(patsubst -I%,-isystem %,$(INCLUDES)) \
	-I$(MINT_ROOT) -I$(MINT_ROOT)/common

$(MINT_OBJ_DIR)/%.o: $(MINT_ROOT)/ns2-mint/ns/%.cc $(MINT_NS_HDR)
	@mkdir -p $(MINT_OBJ_DIR)
	$(MINT_CXX) -c $< -o $@

$(NS): $(MINT_NS_OBJ) $(MINT_LIBS)
LIB += -Wl,--start-group $(MINT_LIBS) -Wl,--end-group $(MINT_SYS_LIBS)

# vibrod — top-level build.  GNU make; everything lands under $(B).
#
# Layout of the build (one rule per kind of thing, no per-file rules):
#   protocol/*.c          -> $(B)/libproto.a     frame codec (pure)
#   model/*.c             -> $(B)/libmodel.a     the paper's model, integrators (pure)
#   observer/*.c          -> $(B)/libobserver.a  estimator, clock servo, measures (pure)
#   daemon/core/*.c       -> $(B)/libcore.a      control core: supervision, modes (pure)
#   config/*.c            -> $(B)/libconfig.a    configuration (inih)
#   gen/*.c               -> $(B)/libgen.a       doc generators: DBC, protocol.md,
#                                                  example config, man page, mode table
#   gen/vibro-gen.c       -> $(B)/vibro-gen      prints any of them (make docs)
#   daemon/*.c (no main)  -> $(B)/libshell.a     I/O shell helpers (sockets, logs, ...)
#   daemon/vibrod.c       -> $(B)/vibrod
#   daemon/vibroctl.c     -> $(B)/vibroctl
#   plant/*.c             -> $(B)/vibro-plant    (all but main.c also in libplant.a,
#                                                  so unit tests can use the plant's nodes)
#   tests/unit/test_X.c   -> $(B)/tests/test_X   (cmocka; links the archives listed
#                                                  in TEST_LIBS_test_X, default: all)

B        ?= build
PKG_CONFIG ?= pkg-config
VERSION  := $(shell git describe --always --dirty 2>/dev/null || echo 0.1)

CC       ?= cc
WARN      = -Wall -Wextra -Werror -Wshadow -Wconversion -Wno-sign-conversion \
            -Wstrict-prototypes -Wmissing-prototypes -Wformat=2 -Wundef -Wvla \
            -Wpointer-arith -Wcast-qual -Wwrite-strings
OPT      ?= -O2 -g
PKGS      = libsocketcan libsystemd inih
PKG_CFLAGS := $(shell $(PKG_CONFIG) --cflags $(PKGS) 2>/dev/null)
PKG_LIBS   := $(shell $(PKG_CONFIG) --libs $(PKGS) 2>/dev/null)
CMOCKA_LIBS := $(shell $(PKG_CONFIG) --libs cmocka 2>/dev/null || echo -lcmocka)
CPPFLAGS += -I. -DVIBRO_VERSION='"$(VERSION)"' -D_GNU_SOURCE
CFLAGS   ?=
CFLAGS   += -std=gnu11 $(OPT) $(WARN) -MMD -MP $(PKG_CFLAGS)
LDLIBS   += $(PKG_LIBS) -lm

PROTO_SRC := $(wildcard protocol/*.c)
MODEL_SRC := $(wildcard model/*.c)
OBS_SRC   := $(wildcard observer/*.c)
MAINS     := daemon/vibrod.c daemon/vibroctl.c
SHELL_SRC := $(filter-out $(MAINS),$(wildcard daemon/*.c))
CORE_SRC  := $(wildcard daemon/core/*.c)
CONFIG_SRC := $(wildcard config/*.c)
GEN_SRC   := $(filter-out gen/vibro-gen.c,$(wildcard gen/*.c))
PLANT_SRC := $(wildcard plant/*.c)
TEST_SRC  := $(wildcard tests/unit/test_*.c)

obj = $(patsubst %.c,$(B)/obj/%.o,$(1))
PROTO_A := $(B)/libproto.a
MODEL_A := $(B)/libmodel.a
OBS_A   := $(B)/libobserver.a
SHELL_A := $(B)/libshell.a
CORE_A  := $(B)/libcore.a
CONFIG_A := $(B)/libconfig.a
GEN_A   := $(B)/libgen.a
PLANT_A := $(B)/libplant.a
TESTSUP_A := $(B)/libtestsupport.a
ALL_A   := $(GEN_A) $(SHELL_A) $(CONFIG_A) $(CORE_A) $(OBS_A) $(MODEL_A) $(PROTO_A)

PROGS := $(if $(wildcard daemon/vibrod.c),$(B)/vibrod) \
         $(if $(wildcard daemon/vibroctl.c),$(B)/vibroctl) \
         $(if $(PLANT_SRC),$(B)/vibro-plant)
PROGS += $(if $(wildcard gen/vibro-gen.c),$(B)/vibro-gen)
PROGS += $(if $(wildcard tests/bench/obs_score.c),$(B)/obs-score)
TESTS := $(patsubst tests/unit/%.c,$(B)/tests/%,$(TEST_SRC)) $(B)/tests/malloc_count.so

.PHONY: all check unit integration faults demo install clean format format-check deps bench docs
.DEFAULT_GOAL := all

all: $(PROGS) $(TESTS)

# ---- archives and programs ------------------------------------------------
$(B)/obj/%.o: %.c
	@mkdir -p $(@D)
	$(CC) $(CPPFLAGS) $(CFLAGS) -c -o $@ $<

$(PROTO_A): $(call obj,$(PROTO_SRC))
$(MODEL_A): $(call obj,$(MODEL_SRC))
$(OBS_A): $(call obj,$(OBS_SRC))
$(SHELL_A): $(call obj,$(SHELL_SRC))
$(CORE_A): $(call obj,$(CORE_SRC))
$(CONFIG_A): $(call obj,$(CONFIG_SRC))
$(GEN_A): $(call obj,$(GEN_SRC))
$(PLANT_A): $(call obj,$(filter-out plant/main.c,$(PLANT_SRC)))
$(TESTSUP_A): $(call obj,tests/unit/support.c)
$(ALL_A) $(PLANT_A) $(TESTSUP_A):
	@mkdir -p $(@D)
	rm -f $@ && $(AR) rcs $@ $^

$(B)/vibrod: $(call obj,daemon/vibrod.c) $(ALL_A)
$(B)/vibroctl: $(call obj,daemon/vibroctl.c) $(SHELL_A) $(GEN_A) $(PROTO_A)
$(B)/vibro-plant: $(call obj,plant/main.c) $(PLANT_A) $(ALL_A)
$(B)/vibro-gen: $(call obj,gen/vibro-gen.c) $(GEN_A) $(CONFIG_A) $(CORE_A) $(OBS_A) $(MODEL_A) $(PROTO_A)
# tests/bench/obs_run.c: one scoring scenario, built once for both of its users.
OBS_RUN_O := $(call obj,tests/bench/obs_run.c)
$(B)/obs-score: $(call obj,tests/bench/obs_score.c) $(OBS_RUN_O) $(PLANT_A) $(ALL_A)
$(PROGS):
	$(CC) $(LDFLAGS) -o $@ $(filter %.o,$^) $(filter %.a,$^) $(LDLIBS)

# Unit tests: each links the archives named in TEST_LIBS_<name> (default all),
# so a test of the codec does not need the observer to build.
TEST_LIBS_test_proto := $(GEN_A) $(PROTO_A)
TEST_LIBS_test_proto_fuzz := $(PROTO_A)
TEST_LIBS_test_supervise := $(CORE_A)
TEST_LIBS_test_core := $(CONFIG_A) $(CORE_A) $(OBS_A) $(MODEL_A) $(PROTO_A)
TEST_LIBS_test_core_edges := $(CONFIG_A) $(CORE_A) $(OBS_A) $(MODEL_A) $(PROTO_A)
TEST_LIBS_test_estimate := $(CONFIG_A) $(CORE_A) $(PLANT_A) $(OBS_A) $(MODEL_A) $(PROTO_A)
TEST_LIBS_test_mode := $(GEN_A) $(CONFIG_A) $(CORE_A) $(OBS_A) $(MODEL_A) $(PROTO_A)
TEST_LIBS_test_mode_edges := $(CONFIG_A) $(CORE_A) $(OBS_A) $(MODEL_A) $(PROTO_A)
TEST_LIBS_test_hold := $(CORE_A)
TEST_LIBS_test_plant_nodes := $(PLANT_A) $(OBS_A) $(MODEL_A) $(PROTO_A)
TEST_LIBS_test_model := $(OBS_A) $(MODEL_A)
TEST_LIBS_test_model_rigs := $(MODEL_A)
TEST_LIBS_test_waveform := $(OBS_A) $(MODEL_A)
TEST_LIBS_test_obs := $(PLANT_A) $(OBS_A) $(MODEL_A) $(PROTO_A)
$(B)/tests/test_obs: $(OBS_RUN_O)
TEST_LIBS_test_measure := $(OBS_A) $(MODEL_A)
TEST_LIBS_test_sclock := $(OBS_A) $(MODEL_A)
TEST_LIBS_test_clock := $(SHELL_A)
TEST_LIBS_test_plant_fmt := $(PLANT_A)
TEST_LIBS_test_config := $(GEN_A) $(CONFIG_A) $(CORE_A) $(OBS_A) $(MODEL_A) $(PROTO_A)
$(B)/vibro-plant $(B)/vibrod $(B)/tests/test_record: LDLIBS += -pthread
define test_rule
$(B)/tests/$(1): $(call obj,tests/unit/$(1).c) $(TESTSUP_A) $$(or $$(TEST_LIBS_$(1)),$(ALL_A))
	@mkdir -p $$(@D)
	$$(CC) $$(LDFLAGS) -o $$@ $$(filter %.o,$$^) $$(filter %.a,$$^) $$(LDLIBS) $(CMOCKA_LIBS)
endef
$(foreach t,$(patsubst tests/unit/%.c,%,$(TEST_SRC)),$(eval $(call test_rule,$(t))))

# The LD_PRELOAD shim of the no-allocation test (tests/integration/).
$(B)/tests/malloc_count.so: tests/integration/malloc_count.c
	@mkdir -p $(@D)
	$(CC) -std=gnu11 -O2 -Wall -Wextra -Werror -fPIC -shared -o $@ $< -ldl

-include $(shell find $(B)/obj -name '*.d' 2>/dev/null)

# ---- checks -----------------------------------------------------------------
deps:
	@sh tests/deps.sh

# `make check` = deps, build, format, the unit and host tests under ASan+UBSan,
# each fuzz target for CHECK_FUZZ_SECONDS, valgrind of vibrod --replay and
# vibroctl decode, unit tests, integration tests on
# vcan (natively or in the VM), then one summary line "N passed, N failed".
check: deps
	@$(MAKE) --no-print-directory all
	@$(MAKE) --no-print-directory format-check
	@$(MAKE) --no-print-directory sanitize-quick
	@$(MAKE) --no-print-directory fuzz FUZZ_SECONDS=$(CHECK_FUZZ_SECONDS)
	@$(MAKE) --no-print-directory valgrind-quick
	@B=$(B) FAULTS=$(CHECK_FAULTS) sh tests/run-tests.sh

# The fault suite's part of `make check`: fast, all or none.
CHECK_FAULTS ?= fast

unit: all
	@B=$(B) ONLY=unit sh tests/run-tests.sh

integration: all
	@B=$(B) ONLY=integration sh tests/run-tests.sh

# The whole fault suite on vcan (one VM boot); its table: docs/reliability.md.
faults: all
	@B=$(B) ONLY=faults FAULTS=all sh tests/run-tests.sh

FORMAT_FILES = $(shell git ls-files '*.c' '*.h' 2>/dev/null)
format-check:
	@command -v clang-format >/dev/null || { echo "format-check: clang-format is missing (apt-get install clang-format)"; exit 1; }
	@out=$$(clang-format --dry-run -Werror $(FORMAT_FILES) 2>&1 | sed -n 's/^\([^:]*\):[0-9]*:[0-9]*: error: code should be clang-formatted.*/\1/p' | sort -u); \
	if [ -n "$$out" ]; then echo "format-check: these files differ from .clang-format (run 'make format'):"; echo "$$out"; exit 1; fi; \
	echo "format-check: ok"

format:
	clang-format -i $(FORMAT_FILES)

# Benchmarks (not timed tests): model speed, vibrod's footprint, the
# observer's scenario set with its floor and its cost per sample.
# Rewrites every file generated from a table (gen/gen.h lists them; the
# drift tests in tests/host and tests/unit fail until this ran after a
# table changed).  Each file is written whole or not at all.
GEN_FILES := dbc:protocol/vibro.dbc protocol:docs/protocol.md \
             config-example:config/vibrod.conf.example config-man:docs/vibrod.conf.5
docs: $(B)/vibro-gen $(B)/vibro-plant
	@for o in $(GEN_FILES); do \
		$(B)/vibro-gen $${o%%:*} >$(B)/gen.tmp && mv $(B)/gen.tmp $${o#*:} || exit 1; \
		echo "docs: $${o#*:}"; \
	done
	$(B)/vibro-gen modes-table | sh gen/splice.sh "mode table" docs/modes.md
	$(B)/vibro-plant rigs --markdown | sh gen/splice.sh rigs docs/modes.md

bench: all
	@B=$(B) sh tests/bench/model.sh
	@B=$(B) sh tests/bench/footprint.sh
	@$(B)/obs-score
	@$(B)/obs-score --bound
	@$(B)/obs-score --bench 200000

demo: deps
	@$(MAKE) --no-print-directory all
	@sh tests/demo.sh

# ---- reliability: fuzzing, sanitizers, coverage (docs/reliability.md) -----------
# make fuzz [FUZZ_SECONDS=N]  libFuzzer (clang) on each tests/fuzz/fuzz_*.c, N s each
# make sanitize               ASan+UBSan build in $(SAN_B): unit, host and vcan tests,
#                             then valgrind memcheck of vibrod (replay and on vcan)
# make coverage               gcov build in $(COV_B): line/branch report (gcovr)
# make mutate                 mutation check of the mode machine's guards and clamps
# Every build of the tree also links each harness with tests/fuzz/driver.c
# ($(B)/fuzz/replay_X), so the seed corpora and regression inputs replay as a
# host test (tests/host/t_fuzz_corpus.sh) without clang.
FUZZ_TARGETS := $(patsubst tests/fuzz/fuzz_%.c,%,$(wildcard tests/fuzz/fuzz_*.c))
FUZZ_B       ?= build-fuzz
FUZZ_SECONDS ?= 10
CHECK_FUZZ_SECONDS ?= 5
SAN_B        ?= build-san
COV_B        ?= build-cov
SAN_FLAGS     = -fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all \
                -fno-omit-frame-pointer
FUZZ_A       := $(CONFIG_A) $(CORE_A) $(OBS_A) $(MODEL_A) $(PROTO_A)

all: $(patsubst %,$(B)/fuzz/replay_%,$(FUZZ_TARGETS))
$(B)/fuzz/replay_%: $(B)/obj/tests/fuzz/fuzz_%.o $(B)/obj/tests/fuzz/driver.o $(SHELL_A) $(FUZZ_A)
	@mkdir -p $(@D)
	$(CC) $(LDFLAGS) -o $@ $(filter %.o,$^) $(filter %.a,$^) $(LDLIBS)
$(B)/fuzz/fuzz_%: $(B)/obj/tests/fuzz/fuzz_%.o $(SHELL_A) $(FUZZ_A)
	@mkdir -p $(@D)
	$(CC) $(LDFLAGS) -fsanitize=fuzzer -o $@ $(filter %.o,$^) $(filter %.a,$^) $(LDLIBS)
fuzz-bins: $(patsubst %,$(B)/fuzz/fuzz_%,$(FUZZ_TARGETS))
# Objects only pattern rules need would be deleted as intermediates.
.SECONDARY: $(call obj,$(wildcard tests/fuzz/*.c))

.PHONY: fuzz fuzz-bins san-build sanitize sanitize-quick sanitize-vcan valgrind-quick coverage mutate \
	clean-reliability
fuzz:
	@$(MAKE) --no-print-directory B=$(FUZZ_B) CC=clang \
		OPT='-O1 -g $(SAN_FLAGS) -fsanitize=fuzzer-no-link' LDFLAGS='$(SAN_FLAGS)' fuzz-bins
	@B=$(FUZZ_B) FUZZ_SECONDS=$(FUZZ_SECONDS) sh tests/fuzz/run.sh $(FUZZ_TARGETS)

SAN_ENV = ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 \
          UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
san-build:
	@$(MAKE) --no-print-directory B=$(SAN_B) OPT='-O1 -g $(SAN_FLAGS)' LDFLAGS='$(SAN_FLAGS)' all
# Unit and host tests under the sanitizers (part of make check).
sanitize-quick: san-build
	@echo "sanitize: unit and host tests under ASan+UBSan ($(SAN_B))"
	@$(SAN_ENV) B=$(SAN_B) ONLY=unit sh tests/run-tests.sh
	@$(SAN_ENV) B=$(SAN_B) ONLY=host sh tests/run-tests.sh
# t_daemon_no_malloc preloads a counting malloc, which ASan's cannot share
# the process with (ASan aborts in its own start-up).  The sanitized vibrod
# needs about twice the CPU, more than the emulated guest has at the default
# 2 kHz ADC: the rig runs at SAN_ADC_RATE_HZ (docs/reliability.md).
SAN_ADC_RATE_HZ ?= 1000
sanitize: sanitize-quick sanitize-vcan
	@$(MAKE) --no-print-directory all
	@B=$(B) sh tests/sanitize/valgrind.sh
# The vcan integration tests alone on the sanitized build (one VM boot).
# Every report also goes to a file under $(SAN_B)/san-reports (the tests'
# own logs are deleted with their scratch folders); any file there fails it.
SAN_REPORTS = $(CURDIR)/$(SAN_B)/san-reports
sanitize-vcan: san-build
	@echo "sanitize: vcan integration tests under ASan+UBSan ($(SAN_B), ADC at $(SAN_ADC_RATE_HZ) Hz)"
	@rm -rf $(SAN_REPORTS) && mkdir -p $(SAN_REPORTS)
	@ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:log_path=$(SAN_REPORTS)/asan \
		UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1:log_path=$(SAN_REPORTS)/ubsan \
		VIBRO_TEST_ADC_RATE_HZ=$(SAN_ADC_RATE_HZ) VIBRO_TEST_SKIP=t_daemon_no_malloc \
		B=$(SAN_B) ONLY=integration sh tests/run-tests.sh; rc=$$?; \
	if [ -n "$$(ls $(SAN_REPORTS))" ]; then \
		echo "sanitize: reports in $(SAN_REPORTS):"; ls $(SAN_REPORTS); head -n 30 $(SAN_REPORTS)/*; exit 1; \
	fi; echo "sanitize: no sanitizer report ($(SAN_REPORTS) empty)"; exit $$rc
# Its host half (seconds; part of make check).
valgrind-quick: all
	@VG_SKIP_VCAN=1 B=$(B) sh tests/sanitize/valgrind.sh

# Atomic counters: the plant's calib, targets and map run the model in
# threads, and plain counters raced there gave gcov negative branch counts
# that gcovr refuses (model/integrate.c "branch 1 taken -1516").
COV_FLAGS := --coverage -fprofile-update=atomic
coverage:
	@$(MAKE) --no-print-directory B=$(COV_B) OPT='-O0 -g $(COV_FLAGS)' LDFLAGS='$(COV_FLAGS)' all
	@find $(COV_B) -name '*.gcda' -delete
	@B=$(COV_B) ONLY=unit sh tests/run-tests.sh >/dev/null || true
	@B=$(COV_B) ONLY=host sh tests/run-tests.sh >/dev/null || true
	@COV_B=$(COV_B) sh tests/sanitize/coverage.sh

mutate:
	@/usr/bin/python3 tests/sanitize/mutate.py

clean: clean-reliability
clean-reliability:
	rm -rf $(SAN_B) $(FUZZ_B) $(COV_B)

# ---- install ------------------------------------------------------------------
# make install [PREFIX=/usr/local] [DESTDIR=] [SYSTEMDUNITDIR=...]: one list,
# INSTALLED (mode:source:destination), drives both install and uninstall, so
# uninstall removes exactly what install put there.  /etc/vibrod is never
# written: the tmpfiles.d entry creates the folder, the example config goes to
# DOCDIR.  Man pages of the programs are generated from their --help
# (docs/man-from-help.sh, docs/*.h2m), vibrod.conf(5) from the key table
# (tests/host/t_config_docs.sh checks it).
PREFIX   ?= /usr/local
DESTDIR  ?=
BINDIR   ?= $(PREFIX)/bin
SBINDIR  ?= $(PREFIX)/sbin
MANDIR   ?= $(PREFIX)/share/man
DOCDIR   ?= $(PREFIX)/share/doc/vibrod
SYSTEMDUNITDIR ?= $(shell $(PKG_CONFIG) --variable=systemdsystemunitdir systemd 2>/dev/null || echo /lib/systemd/system)
TMPFILESDIR ?= $(shell $(PKG_CONFIG) --variable=tmpfilesdir systemd 2>/dev/null || echo /usr/lib/tmpfiles.d)

INSTALLED = 755:$(B)/vibrod:$(SBINDIR)/vibrod \
	755:$(B)/vibroctl:$(BINDIR)/vibroctl \
	755:$(B)/vibro-plant:$(BINDIR)/vibro-plant \
	644:$(B)/systemd/vibrod@.service:$(SYSTEMDUNITDIR)/vibrod@.service \
	644:$(B)/systemd/vibrod.service:$(SYSTEMDUNITDIR)/vibrod.service \
	644:systemd/vibrod.tmpfiles:$(TMPFILESDIR)/vibrod.conf \
	644:systemd/vibrod@.service.d/realtime.conf.example:$(DOCDIR)/realtime.conf.example \
	644:systemd/vibrod@.service.d/metrics.conf.example:$(DOCDIR)/metrics.conf.example \
	644:systemd/80-vibrod-can.network.example:$(DOCDIR)/80-vibrod-can.network.example \
	644:config/vibrod.conf.example:$(DOCDIR)/vibrod.conf.example \
	644:$(B)/man/vibrod.8:$(MANDIR)/man8/vibrod.8 \
	644:$(B)/man/vibroctl.1:$(MANDIR)/man1/vibroctl.1 \
	644:$(B)/man/vibro-plant.1:$(MANDIR)/man1/vibro-plant.1 \
	644:docs/vibrod.conf.5:$(MANDIR)/man5/vibrod.conf.5
inst_field = $(word $(2),$(subst :, ,$(1)))

.PHONY: uninstall units man test-systemd

# The tests under real systemd alone (one VM boot; make check runs them too).
test-systemd: all
	@B=$(B) ONLY=systemd sh tests/run-tests.sh

# The template with the sbin path; vibrod.service (one bus, interface from
# the config) is the same unit without the instance: no device binding, no
# -i, folders without the /%i.  Fails if an instance specifier is left.
units: $(B)/systemd/vibrod@.service $(B)/systemd/vibrod.service
$(B)/systemd/vibrod@.service: systemd/vibrod@.service Makefile
	@mkdir -p $(@D)
	sed 's|@SBINDIR@|$(SBINDIR)|g' $< >$@
$(B)/systemd/vibrod.service: $(B)/systemd/vibrod@.service Makefile
	sed -e '1i # vibrod.service: vibrod on the bus of /etc/vibrod/vibrod.conf ([can] interface);\n# generated from vibrod@.service by make install, see that file.' -e '1,/^\[Unit\]/{/^#/d;}' \
		-e '/%i/{/^#/d;}' -e '/sys-subsystem-net-devices-%i/d' -e 's/ on %i$$//' \
		-e 's|^ExecStart=.*|ExecStart=$(SBINDIR)/vibrod|' \
		-e 's#^\(Runtime\|State\|Logs\)Directory=vibrod/%i$$#\1Directory=vibrod#' $< >$@.tmp
	@if grep -n '%i' $@.tmp; then echo "$@: an instance specifier is left (see the sed above)"; rm -f $@.tmp; exit 1; fi
	mv $@.tmp $@

# Man pages of the programs: the sections of docs/NAME.S.h2m around the
# program's --help kept verbatim (docs/man-from-help.sh).
man: $(B)/man/vibrod.8 $(B)/man/vibroctl.1 $(B)/man/vibro-plant.1
$(B)/man/vibrod.8: $(B)/vibrod docs/vibrod.8.h2m docs/man-from-help.sh
$(B)/man/vibroctl.1: $(B)/vibroctl docs/vibroctl.1.h2m docs/man-from-help.sh
$(B)/man/vibro-plant.1: $(B)/vibro-plant docs/vibro-plant.1.h2m docs/man-from-help.sh
$(B)/man/vibro-plant.1: MAN_SUBCOMMANDS = bus run
$(B)/man/%:
	@mkdir -p $(@D)
	sh docs/man-from-help.sh $< $(subst .,,$(suffix $@)) $(filter %.h2m,$^) $(VERSION) $(MAN_SUBCOMMANDS) >$@.tmp
	mv $@.tmp $@

install: all units man
	$(foreach f,$(INSTALLED),install -D -m $(call inst_field,$(f),1) $(call inst_field,$(f),2) $(DESTDIR)$(call inst_field,$(f),3) && \
	) true

# Into a staged tree (DESTDIR), the folders install -D made go too, up to
# DESTDIR and no further; on the real system only vibrod's own DOCDIR.
uninstall:
	rm -f $(foreach f,$(INSTALLED),$(DESTDIR)$(call inst_field,$(f),3))
	$(if $(DESTDIR),cd $(DESTDIR) && for d in $(sort $(foreach f,$(INSTALLED),$(patsubst /%,%,$(dir $(call inst_field,$(f),3))))); do \
		rmdir -p --ignore-fail-on-non-empty $$d 2>/dev/null; done; true)
	rmdir $(DESTDIR)$(DOCDIR) 2>/dev/null || true

clean:
	rm -rf $(B)

/* fuzz_config.c — the configuration parser on whole files.  The input is
 * written to a file and loaded with config_load, as vibrod -c and
 * --check-config do (embedded NULs and all).  Invariants: the status is one
 * of enum config_status; a refusal names the problem; an accepted config
 * passes config_validate; written with config_write_ini and loaded again,
 * it gives the same INI text (issue 12 item 8's round-trip bugs). */
#include <stdbool.h>
#include <string.h>
#include <unistd.h>

#include "config/config.h"
#include "tests/fuzz/fuzz.h"

struct text {
	char buf[64 * 1024];
	size_t used;
	bool overflow;
};

static void put(void *ctx, const char *s)
{
	struct text *t = ctx;
	size_t n = strlen(s);
	if (t->used + n >= sizeof(t->buf)) {
		t->overflow = true;
		return;
	}
	memcpy(t->buf + t->used, s, n + 1);
	t->used += n;
}

static char scratch[256];

static void scratch_remove(void)
{
	unlink(scratch);
}

static const char *scratch_path(void)
{
	if (!scratch[0]) {
		const char *dir = getenv("TMPDIR");
		snprintf(scratch, sizeof(scratch), "%s/vibro-fuzz-config.%ld.conf",
			 dir && dir[0] ? dir : "/tmp", (long)getpid());
		atexit(scratch_remove);
	}
	return scratch;
}

static int load_bytes(const void *data, size_t size, struct vibro_config *cfg, char *err,
		      size_t errlen)
{
	FILE *f = fopen(scratch_path(), "wb");
	FUZZ_CHECK(f != NULL, "cannot write %s", scratch_path());
	FUZZ_CHECK(fwrite(data, 1, size, f) == size && fclose(f) == 0, "cannot write %s",
		   scratch_path());
	config_defaults(cfg);
	return config_load(scratch_path(), cfg, err, errlen);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	static struct vibro_config cfg, again;
	static struct text t1, t2;
	char err[1024] = "";
	if (size > 32 * 1024)
		return 0;
	int rc = load_bytes(data, size, &cfg, err, sizeof(err));
	FUZZ_CHECK(rc <= 0 && strcmp(config_strerror(rc), "unknown status") != 0,
		   "config_load returned %d", rc);
	if (rc < 0) {
		FUZZ_CHECK(err[0] != '\0', "refused (%s) without a message", config_strerror(rc));
		return 0;
	}
	FUZZ_CHECK(config_validate(&cfg, err, sizeof(err)) == 0,
		   "loaded, but config_validate refuses it: %s", err);
	t1.used = 0;
	t1.overflow = false;
	config_write_ini(&cfg, false, put, &t1);
	FUZZ_CHECK(!t1.overflow, "config_write_ini wrote more than %zu bytes", sizeof(t1.buf));
	rc = load_bytes(t1.buf, t1.used, &again, err, sizeof(err));
	FUZZ_CHECK(rc == 0, "config_write_ini output does not load back: %s", err);
	t2.used = 0;
	t2.overflow = false;
	config_write_ini(&again, false, put, &t2);
	FUZZ_CHECK(t1.used == t2.used && memcmp(t1.buf, t2.buf, t1.used) == 0,
		   "write -> load -> write changes the config");
	return 0;
}

/* test_model_rigs.c — the named rig presets (model/model_rigs.c): every
 * preset is a valid parameter set, "default" is the calibrated rig, the
 * law rigs carry the numbers of docs/modes.md, unknown names are refused. */
#include <errno.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "model/model.h"
#include "model/model_rigs.h"

static double key_of(const struct model_params *p, const char *key)
{
	double v = -1.0;
	assert_int_equal(model_param_get(p, key, &v), 0);
	return v;
}

static void test_default_preset_is_the_calibrated_rig(void **st)
{
	(void)st;
	const struct model_rig *r = model_rig_at(0);
	assert_non_null(r);
	assert_string_equal(r->name, "default");
	assert_ptr_equal(model_rig_find("default"), r);
	struct model_params p, d = model_params_default();
	memset(&p, 0x5a, sizeof(p));
	assert_int_equal(model_rig_preset("default", &p), 0);
	for (size_t i = 0; i < model_param_count(); i++) {
		const char *k = model_param_at(i)->key;
		if (key_of(&p, k) != key_of(&d, k))
			fail_msg("preset default: %s = %g, model_params_default %g", k,
				 key_of(&p, k), key_of(&d, k));
	}
}

/* Every row: a unique name, a doc line and a source, keys of the parameter
 * table, each once and in range; a preset starts from the default, so a
 * key the row does not name keeps the default. */
static void test_every_preset_is_valid(void **st)
{
	(void)st;
	assert_true(model_rig_count() >= 3);
	assert_null(model_rig_at(model_rig_count()));
	for (size_t i = 0; i < model_rig_count(); i++) {
		const struct model_rig *r = model_rig_at(i);
		assert_true(r->name && *r->name && r->doc && *r->doc && r->source && *r->source);
		assert_ptr_equal(model_rig_find(r->name), r);
		struct model_params p, d = model_params_default();
		assert_int_equal(model_rig_preset(r->name, &p), 0);
		size_t n = 0;
		for (; n < MODEL_RIG_MAXKEYS && r->set[n].key; n++) {
			const char *k = r->set[n].key;
			if (!model_param_find(k))
				fail_msg("preset %s: key %s is not a model parameter", r->name, k);
			for (size_t j = 0; j < n; j++)
				if (strcmp(r->set[j].key, k) == 0)
					fail_msg("preset %s: key %s twice", r->name, k);
			if (key_of(&p, k) != r->set[n].value)
				fail_msg("preset %s: %s = %g, table %g", r->name, k, key_of(&p, k),
					 r->set[n].value);
		}
		assert_true(n < MODEL_RIG_MAXKEYS); /* the NULL end is inside the array */
		for (size_t k = 0; k < model_param_count(); k++) {
			const char *key = model_param_at(k)->key;
			int named = 0;
			for (size_t j = 0; j < n; j++)
				named |= strcmp(r->set[j].key, key) == 0;
			if (!named && key_of(&p, key) != key_of(&d, key))
				fail_msg("preset %s: %s changed but not in its row", r->name, key);
		}
	}
}

/* The numbers docs/modes.md "Rigs for the laws" gives for law rigs A and B. */
static void test_law_rigs_carry_the_documented_numbers(void **st)
{
	(void)st;
	struct model_params p;
	assert_int_equal(model_rig_preset("two_exciters", &p), 0);
	assert_true(key_of(&p, "lk1") == 0.048517 && key_of(&p, "lk2") == 0.032509);
	assert_true(key_of(&p, "m1") == 2.14816 && key_of(&p, "m2") == 0.5);
	assert_true(key_of(&p, "ra1") == 0.03 && key_of(&p, "ra2") == 0.03);
	assert_true(key_of(&p, "c3") == 5900.0); /* the link of the default rig */
	assert_int_equal(model_rig_preset("stand_build", &p), 0);
	assert_true(key_of(&p, "lk1") == 0.010 && key_of(&p, "lk2") == 0.030);
	assert_true(key_of(&p, "m1") + key_of(&p, "m2") == 0.4489 + 1.1211); /* 1.57 kg */
	assert_true(key_of(&p, "r1") == 0.0027052 && key_of(&p, "lt2") == 0.0093571);
}

static void test_unknown_preset_refused(void **st)
{
	(void)st;
	struct model_params p, q;
	memset(&p, 0x5a, sizeof(p));
	q = p;
	assert_int_equal(model_rig_preset("law_c", &p), -ENOENT);
	assert_int_equal(model_rig_preset("", &p), -ENOENT);
	assert_int_equal(model_rig_preset("Default", &p), -ENOENT);
	assert_memory_equal(&p, &q, sizeof(p));
	assert_null(model_rig_find("law_c"));
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_default_preset_is_the_calibrated_rig),
		cmocka_unit_test(test_every_preset_is_valid),
		cmocka_unit_test(test_law_rigs_carry_the_documented_numbers),
		cmocka_unit_test(test_unknown_preset_refused),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}

"""The study configuration file: defaults, round trip, and errors that name the file and the field."""

from dataclasses import replace

import pytest

from study_protocol import (
    DEFAULT_FORMS,
    LEGACY_VALUES,
    NO_FORMS,
    ConfigError,
    FormPlan,
    StudyConfig,
    check_config,
    config_hash,
    config_to_toml,
    default_config,
    load_config,
    parse_config,
    write_default_config,
)


def test_the_default_is_the_papers_user_study():
    config = default_config()
    assert config.conditions == ("PL", "EQ", "AQ", "EAQ", "EAQPR")
    assert config.task == "skiing"
    assert (config.practice_minutes, config.session_minutes, config.break_minutes) == (5.0, 10.0, 0.0)
    assert config.questionnaires == ("sus", "tlx", "acceptance")
    assert config.decision_rate_hz == 15.0  # the study's settings of learning (a file without them: as before)
    assert (config.update_interval_s, config.learner_profile) == (10.0, "calibrated-skiing")  # protocol v2
    assert config.n_conditions == 5


def test_the_default_file_is_written_once_and_reads_back_equal(tmp_path):
    path = write_default_config(tmp_path / "study.toml")
    assert load_config(path) == default_config()
    assert "[study]" in path.read_text() and 'task = "skiing"' in path.read_text()
    with pytest.raises(FileExistsError):
        write_default_config(path)
    assert load_config(path) == default_config()


def test_every_field_round_trips_through_toml():
    config = StudyConfig(
        name='pilot "2"',
        seed=7,
        conditions=("EAQPR", "PL"),
        task="pong",
        practice_minutes=2.5,
        session_minutes=1,
        questionnaires=("tlx",),
        break_minutes=3,
        decision_rate_hz=15.0,
    )
    assert parse_config(config_to_toml(config)) == config


def test_missing_fields_take_the_defaults_but_a_file_without_forms_runs_none():
    config = parse_config("[study]\nseed = 3\nsession_minutes = 8\n")
    assert config == replace(default_config(), seed=3, session_minutes=8.0, forms=NO_FORMS, **LEGACY_VALUES)


OLD_DEFAULT_FILE = """# ICREATe user study configuration (read by study_protocol.load_config).
[study]
name = "icreate-user-study"
seed = 20240611
conditions = ["PL", "EQ", "AQ", "EAQ", "EAQPR"]
task = "skiing"
practice_minutes = 5
session_minutes = 10
questionnaires = ["sus", "tlx", "acceptance"]
break_minutes = 0
# decision_rate_hz = ...  (omitted: use the task's own rate)
forms = { after_consent = [], before_practice = ["demographics"], after_session = ["session_comment"], end = ["ranking", "open_question"] }
"""
"""The default file as written before the study's learning settings existed (and so the config of its stores)."""
OLD_DEFAULT_HASH = "f4155a36949d88c4a2f9f32a572ef198399cd039ef6e0902e94bf94ab8d5b786"
OLD_SHORT_FILE = '[study]\nname = "old-study"\nseed = 11\nconditions = ["PL", "EAQPR"]\ntask = "skiing"\n'
OLD_SHORT_HASH = "00f6ee7cfa0bca50105464400140d3ef1121a2ba1a65996e9d63afe294e4bb72"
"""Their hashes as computed then (the store holds them): a store made from either keeps its hash."""


@pytest.mark.parametrize(("text", "expected"), [(OLD_DEFAULT_FILE, OLD_DEFAULT_HASH), (OLD_SHORT_FILE, OLD_SHORT_HASH)])
def test_a_file_without_the_learning_settings_keeps_its_behaviour_and_its_hash(text, expected):
    config = parse_config(text)
    assert (config.decision_rate_hz, config.update_interval_s, config.learner_profile) == (None, None, "regularised")
    assert config_hash(config) == expected
    written = config_to_toml(config)  # as a store made from it writes it
    assert "# update_interval_s = ...  (omitted: update at episode ends only)" in written
    assert parse_config(written) == config and config_hash(parse_config(written)) == expected
    assert check_config(config) == config  # built in code, checked as a file: the same


def test_the_learning_settings_are_read_written_and_hashed(tmp_path):
    config = parse_config('[study]\ndecision_rate_hz = 12\nupdate_interval_s = 7.5\nlearner_profile = "regularised"\n')
    assert (config.decision_rate_hz, config.update_interval_s, config.learner_profile) == (12.0, 7.5, "regularised")
    assert parse_config(config_to_toml(config)) == config
    assert 'learner_profile = "calibrated-skiing"' in write_default_config(tmp_path / "s.toml").read_text()
    assert "update_interval_s = 10\n" in (tmp_path / "s.toml").read_text()
    hashes = {
        config_hash(c)
        for c in (
            default_config(),
            replace(default_config(), update_interval_s=None),
            replace(default_config(), update_interval_s=5.0),
            replace(default_config(), learner_profile="regularised"),
        )
    }
    assert len(hashes) == 4


def test_an_injected_profile_set_replaces_the_default_one():
    assert parse_config('[study]\nlearner_profile = "tiny"\n', known_profiles={"tiny"}).learner_profile == "tiny"
    with pytest.raises(ConfigError, match=r"learner profile name \(one of: tiny\), got a string 'expressive'"):
        parse_config('[study]\nlearner_profile = "expressive"\n', known_profiles={"tiny"})


def test_a_known_conditions_argument_extends_the_paper_conditions():
    text = '[study]\nconditions = ["ICREATe", "HG-DAgger", "PL"]\n'
    with pytest.raises(ConfigError, match="unknown condition 'ICREATe'"):
        parse_config(text)
    config = parse_config(text, known_conditions={"ICREATe", "HG-DAgger"})
    assert config.conditions == ("ICREATe", "HG-DAgger", "PL")


def test_an_injected_task_set_replaces_the_default_one():
    assert parse_config('[study]\ntask = "reacher"\n', known_tasks={"reacher"}).task == "reacher"
    with pytest.raises(ConfigError, match=r"unknown task 'skiing' \(known: reacher\)"):
        parse_config("[study]\n", known_tasks={"reacher"})


@pytest.mark.parametrize(
    ("body", "field", "problem"),
    [
        ('conditions = ["PL", "XQ"]', "study.conditions", "unknown condition 'XQ' (known: AQ, EAQ, EAQPR, EQ, PL)"),
        ('conditions = ["PL", "PL"]', "study.conditions", "expected each condition once, got PL more than once"),
        ("conditions = []", "study.conditions", "expected a non-empty list of condition names"),
        ('conditions = "PL"', "study.conditions", "expected a non-empty list of condition names, got a string 'PL'"),
        ('task = "tetris"', "study.task", "unknown task 'tetris' (known: cartpole, enduro, pong, skiing)"),
        ("practice_minutes = -1", "study.practice_minutes", "expected a number >= 0, got -1"),
        ("session_minutes = 0", "study.session_minutes", "expected a number > 0, got 0"),
        ('session_minutes = "10"', "study.session_minutes", "expected a number, got a string '10'"),
        ("break_minutes = true", "study.break_minutes", "expected a number, got a boolean True"),
        ("decision_rate_hz = 0", "study.decision_rate_hz", "expected a number > 0, got 0"),
        ("update_interval_s = 0", "study.update_interval_s", "expected a number > 0, got 0"),
        ("update_interval_s = -2.5", "study.update_interval_s", "expected a number > 0, got -2.5"),
        ('update_interval_s = "10"', "study.update_interval_s", "expected a number, got a string '10'"),
        ("update_interval_s = nan", "study.update_interval_s", "expected a number, got a number nan"),
        (
            'learner_profile = "fancy"',
            "study.learner_profile",
            "expected a learner profile name (one of: calibrated-skiing, expressive, regularised), got a string 'fancy'",
        ),
        (
            "learner_profile = 0",
            "study.learner_profile",
            "expected a learner profile name (one of: calibrated-skiing, expressive, regularised), got an integer 0",
        ),
        ("seed = -4", "study.seed", "expected a non-negative integer, got an integer -4"),
        ("seed = 1.5", "study.seed", "expected a non-negative integer, got a number 1.5"),
        (
            'questionnaires = ["sus", "ueq"]',
            "study.questionnaires",
            "unknown questionnaire 'ueq' (known: acceptance, sus, tlx)",
        ),
        ("sesion_minutes = 10", "study.sesion_minutes", "unknown field"),
        ('name = ""', "study.name", "expected a non-empty string"),
    ],
)
def test_bad_fields_are_refused_naming_file_and_field(tmp_path, body, field, problem):
    path = tmp_path / "study.toml"
    path.write_text(f"[study]\n{body}\n")
    with pytest.raises(ConfigError) as caught:
        load_config(path)
    assert (caught.value.file, caught.value.field) == (str(path), field)
    assert problem in caught.value.problem
    assert str(caught.value).startswith(f"{path}: field '{field}': ")


def test_malformed_toml_names_the_file(tmp_path):
    path = tmp_path / "study.toml"
    path.write_text('[study]\nconditions = ["PL", "EQ"\n')
    with pytest.raises(ConfigError, match=r"study.toml: field '<syntax>': not valid TOML"):
        load_config(path)


def test_structure_errors():
    with pytest.raises(ConfigError, match="field 'study': missing"):
        parse_config("seed = 3\n".replace("seed = 3", ""))
    with pytest.raises(ConfigError, match="field 'seed': unknown table"):
        parse_config("seed = 3\n[study]\n")
    with pytest.raises(ConfigError, match=r"nowhere.toml: field '<file>': cannot be read: No such file"):
        load_config("nowhere.toml")


def test_configs_built_in_code_get_the_same_checks():
    assert check_config(replace(default_config(), conditions=("AQ", "EQ"))).conditions == ("AQ", "EQ")
    with pytest.raises(ConfigError, match="field 'study.conditions': unknown condition 'ZZ'"):
        check_config(replace(default_config(), conditions=("ZZ",)))


def test_the_config_hash_is_stable_and_sensitive_to_every_field():
    base = config_hash(default_config())
    assert base == config_hash(parse_config(config_to_toml(default_config())))
    assert len(base) == 64
    changed = [
        replace(default_config(), seed=1),
        replace(default_config(), conditions=("PL", "EQ")),
        replace(default_config(), decision_rate_hz=10.0),
    ]
    assert len({base, *map(config_hash, changed)}) == 4


FORMS_TOML = (
    '[study]\nforms = { before_practice = ["demographics"], after_session = ["session_comment"], end = ["ranking"] }\n'
)


def test_forms_are_placed_by_position_and_written_back_unchanged():
    config = parse_config(FORMS_TOML)
    assert config.forms == FormPlan(
        before_practice=("demographics",), after_session=("session_comment",), end=("ranking",)
    )
    assert config.forms.all == ("demographics", "session_comment", "ranking")
    assert parse_config(config_to_toml(config)) == config
    assert parse_config(config_to_toml(default_config())).forms == DEFAULT_FORMS
    assert DEFAULT_FORMS.all == ("demographics", "session_comment", "ranking", "open_question")


@pytest.mark.parametrize(
    "forms, field, problem",
    [
        (
            '{ before_session = ["demographics"] }',
            "study.forms.before_session",
            "unknown position (known positions: after_consent, before_practice, after_session, end)",
        ),
        (
            '{ end = ["demografics"] }',
            "study.forms.end",
            "unknown form 'demografics' (known: acceptance, demographics,",
        ),
        ('{ end = ["open_question", "open_question"] }', "study.forms.end", "open_question more than once"),
        ('{ after_session = ["sus"] }', "study.forms.after_session", "sus runs after each session already"),
        (
            '{ before_practice = ["ranking"] }',
            "study.forms.before_practice",
            "ranks the conditions met, so it runs only at end, not at 'before_practice'",
        ),
        ('["demographics"]', "study.forms", "expected a table of positions"),
        ('{ end = "ranking" }', "study.forms.end", "expected a non-empty list of form names"),
    ],
)
def test_bad_forms_are_refused_naming_the_position(forms, field, problem):
    with pytest.raises(ConfigError) as caught:
        parse_config(f"[study]\nforms = {forms}\n", "study.toml")
    assert caught.value.field == field
    assert problem in caught.value.problem


def test_the_scored_questionnaires_and_the_other_forms_are_kept_apart():
    with pytest.raises(ConfigError, match=r"unknown questionnaire 'session_comment' \(known: acceptance, sus, tlx\)"):
        parse_config('[study]\nquestionnaires = ["sus", "session_comment"]\n')

"""Participant ids, schedules and derived seeds."""

from dataclasses import replace

import pytest

from study_protocol import (
    DuplicateParticipantError,
    ParticipantIdError,
    ProtocolError,
    check_new_participant_id,
    default_config,
    participant_schedule,
    practice_seed,
    session_seed,
    validate_participant_id,
)


@pytest.mark.parametrize("good", ["P001", "p", "7", "pilot-3", "S12_b", "A" * 32])
def test_valid_ids(good):
    assert validate_participant_id(good) == good


@pytest.mark.parametrize("bad", ["", "-P1", "_x", "P 01", "P/01", "Pé", "A" * 33, None, 17, "P01\n"])
def test_invalid_ids_are_refused_with_the_rule(bad):
    with pytest.raises(ParticipantIdError, match=r"expected a participant id of 1-32 ASCII letters"):
        validate_participant_id(bad)


def test_a_new_id_that_exists_already_is_refused_ignoring_case():
    assert check_new_participant_id("P003", ["P001", "P002"]) == "P003"
    with pytest.raises(DuplicateParticipantError, match="participant 'P002' exists already; resume"):
        check_new_participant_id("P002", ["P001", "P002"])
    with pytest.raises(DuplicateParticipantError, match="exists already as 'P001' \\(ids ignore case\\)"):
        check_new_participant_id("p001", ["P001"])


def test_seeds_are_pinned_deterministic_values():
    # Regression pins: changing the derivation would silently change every study's seeds.
    assert session_seed(20240611, 0, "PL") == session_seed(20240611, 0, "PL")
    assert session_seed(20240611, 3, "EAQ") == 465945024
    assert practice_seed(20240611, 3) == 281775722


def test_seeds_differ_across_participants_conditions_and_studies():
    seeds = {session_seed(s, i, c) for s in (1, 2) for i in range(20) for c in ("PL", "EQ", "AQ", "EAQ", "EAQPR")}
    assert len(seeds) == 200
    assert all(0 <= seed < 2**32 for seed in seeds)
    assert practice_seed(1, 0) not in seeds


def test_paired_seeds_give_a_participant_one_seed_for_all_conditions():
    config = default_config()
    assert config.paired_seeds
    schedule = participant_schedule(config, 3)
    assert len(set(schedule.seeds)) == 1
    assert schedule.seed("PL") == session_seed(config.seed, 3, None) != session_seed(config.seed, 3, "PL")
    assert participant_schedule(config, 4).seed("PL") != schedule.seed("PL")  # participants still differ
    assert schedule.practice_seed != schedule.seed("PL")


def test_the_schedule_records_order_positions_and_seeds():
    config = replace(default_config(), paired_seeds=False)  # a seed per condition (a file without paired_seeds)
    schedule = participant_schedule(config, 3)
    assert schedule.order_id == 3
    assert schedule.conditions == ("EAQ", "EAQPR", "AQ", "PL", "EQ")
    assert [schedule.position(c) for c in ("PL", "EQ", "AQ", "EAQ", "EAQPR")] == [4, 5, 3, 1, 2]
    assert schedule.seed("EAQ") == session_seed(config.seed, 3, "EAQ") == 465945024
    assert participant_schedule(config, 13) == participant_schedule(config, 13)
    # a condition keeps its seed whatever position it lands at
    assert participant_schedule(config, 13).conditions == schedule.conditions
    assert participant_schedule(config, 13).seed("EAQ") != schedule.seed("EAQ")
    with pytest.raises(ProtocolError, match="condition 'ICREATe' is not in this order"):
        schedule.position("ICREATe")

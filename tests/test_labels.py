"""Label tables (paper Tables 3 and 6) and conversions between names, masks and fault vectors."""

import numpy as np
import pytest

from gluondiag import labels
from gluondiag.labels import (
    ALL_LABELS,
    FAULT_LABELS,
    FAULT_TYPES,
    MF_LABELS,
    PLANT_FAULT_TYPES,
    SF_LABELS,
    Excitation,
    excitation_matrix,
    fault_code,
    fault_label,
    faults_to_mask,
    format_fault_spec,
    label_to_mask,
    mask_to_label,
    parse_fault_spec,
)

# Paper Table 3, row by row (joints 1..6; 1 = faulty). Norm is label 0, all healthy (text).
TABLE_3 = {
    "Norm": [0, 0, 0, 0, 0, 0],
    "SF1": [1, 0, 0, 0, 0, 0],
    "SF2": [0, 1, 0, 0, 0, 0],
    "SF3": [0, 0, 1, 0, 0, 0],
    "SF4": [0, 0, 0, 1, 0, 0],
    "SF5": [0, 0, 0, 0, 1, 0],
    "SF6": [0, 0, 0, 0, 0, 1],
    "MF1": [1, 1, 0, 0, 0, 0],
    "MF2": [0, 1, 1, 0, 0, 0],
    "MF3": [1, 1, 1, 0, 0, 0],
    "MF4": [0, 1, 1, 1, 0, 0],
    "MF5": [1, 1, 1, 1, 0, 0],
    "MF6": [1, 1, 1, 1, 1, 0],
}

# Paper Table 6: label, failure state, Y-force, Z-force.
TABLE_6 = [
    ("JF0", "Norm", (), ()),
    ("JF1", "IF", ("IF_C1",), ("IF_C2",)),
    ("JF2", "OFZ", (), ("OF",)),
    ("JF3", "OFY", ("OF",), ()),
    ("JF4", "IF+OF", ("OF", "IF_C1"), ("IF_C2",)),
    ("JF5", "OF+OF", ("OF",), ("OF",)),
]
BALL_ROW = ("JF6", "BF", ("BF_C1",), ("BF_C2",))  # beyond the paper: the plant's ball defect


def test_table_3():
    assert ALL_LABELS == tuple(TABLE_3)
    assert SF_LABELS == ("Norm", "SF1", "SF2", "SF3", "SF4", "SF5", "SF6")
    assert MF_LABELS == ("Norm", "MF1", "MF2", "MF3", "MF4", "MF5", "MF6")
    for name, row in TABLE_3.items():
        np.testing.assert_array_equal(label_to_mask(name), np.array(row, dtype=bool))
        assert labels.LABEL_JOINTS[name] == tuple(np.flatnonzero(row) + 1)


def test_table_6():
    assert FAULT_LABELS == tuple(row[0] for row in TABLE_6)
    for code, (label, short, y_force, z_force) in enumerate(TABLE_6):
        fault = FAULT_TYPES[code]
        assert (fault.code, fault.label, fault.short) == (code, label, short)
        assert fault.y_force == tuple(Excitation(c) for c in y_force)
        assert fault.z_force == tuple(Excitation(c) for c in z_force)
        assert fault.description


def test_the_plant_table_is_table_6_and_the_ball_fault():
    assert len(FAULT_TYPES) == 6 and PLANT_FAULT_TYPES[:6] == FAULT_TYPES
    ball = PLANT_FAULT_TYPES[6]
    assert (ball.code, ball.label, ball.short) == (6, *BALL_ROW[:2])
    assert fault_code("ball") == fault_code("bf") == fault_code("JF6") == 6
    np.testing.assert_array_equal(parse_fault_spec("3=BF"), [0, 0, 6, 0, 0, 0])
    assert format_fault_spec([0, 0, 6, 0, 0, 0]) == "3=BF"
    assert labels.code_name(6) == "BF" and fault_label(6) == "JF6"
    with pytest.raises(ValueError, match="0-6"):
        faults_to_mask([0, 0, 7, 0, 0, 0])


def test_excitation_matrix_matches_table_6_and_the_ball_fault():
    gains = excitation_matrix()
    assert gains.shape == (7, 2, 5)
    components = [c.value for c in Excitation]
    for code, (_, _, y_force, z_force) in enumerate(TABLE_6 + [BALL_ROW]):
        for axis, names in enumerate((y_force, z_force)):
            expected = [float(c in names) for c in components]
            np.testing.assert_array_equal(gains[code, axis], expected)


def test_label_mask_round_trip_for_every_label_set():
    for label_set in (SF_LABELS, MF_LABELS, ALL_LABELS):
        masks = label_to_mask(list(label_set))
        assert masks.shape == (len(label_set), 6) and masks.dtype == bool
        np.testing.assert_array_equal(mask_to_label(masks, label_set), label_set)
        assert all(mask_to_label(mask, label_set) == name for mask, name in zip(masks, label_set))


def test_mask_to_label_scalar_and_case():
    assert mask_to_label([0, 1, 1, 1, 0, 0]) == "MF4"
    assert isinstance(mask_to_label(np.zeros(6, bool)), str)
    np.testing.assert_array_equal(label_to_mask(["sf2", " mf1 "]), label_to_mask(["SF2", "MF1"]))


def test_fault_vectors_to_masks_and_labels():
    faults = np.array([[0, 0, 0, 0, 0, 0], [0, 3, 1, 0, 0, 0], [0, 0, 0, 0, 5, 0]])
    masks = faults_to_mask(faults)
    np.testing.assert_array_equal(masks, faults != 0)
    np.testing.assert_array_equal(mask_to_label(masks), ["Norm", "MF2", "SF5"])


def test_fault_code_aliases():
    for code, (label, short, _, _) in enumerate(TABLE_6):
        for alias in (label, label.lower(), short, short.lower(), str(code)):
            assert fault_code(alias) == code
    assert fault_code("normal") == 0
    assert fault_code("IF + OF") == 4
    np.testing.assert_array_equal(fault_code([["OFY", "jf2"], ["Norm", "of+of"]]), [[3, 2], [0, 5]])


def test_fault_code_label_round_trip():
    codes = np.arange(6).reshape(2, 3)
    np.testing.assert_array_equal(fault_code(fault_label(codes)), codes)
    assert fault_label(4) == "JF4"
    assert [fault_code(f.short) for f in FAULT_TYPES] == list(range(6))


def test_parse_fault_spec():
    np.testing.assert_array_equal(parse_fault_spec("3=IF"), [0, 0, 1, 0, 0, 0])
    np.testing.assert_array_equal(parse_fault_spec("2=OFY,3=JF1"), [0, 3, 1, 0, 0, 0])
    np.testing.assert_array_equal(parse_fault_spec(" 6 = of+of , 1=ofz"), [2, 0, 0, 0, 0, 5])
    for healthy in ("", "Norm", " norm "):
        np.testing.assert_array_equal(parse_fault_spec(healthy), np.zeros(6, int))


def test_fault_spec_round_trip():
    rng = np.random.default_rng(0)
    for faults in [np.zeros(6, int), *rng.integers(0, 6, size=(20, 6))]:
        np.testing.assert_array_equal(parse_fault_spec(format_fault_spec(faults)), faults)
    assert format_fault_spec([0, 3, 1, 0, 0, 0]) == "2=OFY,3=IF"
    assert format_fault_spec(np.zeros(6, int)) == "Norm"


@pytest.mark.parametrize("name", ["SF7", "MF0", "", "healthy", 3])
def test_unknown_label_raises(name):
    with pytest.raises(ValueError, match="unknown label"):
        label_to_mask(name)
    with pytest.raises(ValueError, match="unknown label"):
        mask_to_label(np.zeros(6, bool), labels=("Norm", name))


def test_mask_outside_label_set_raises():
    with pytest.raises(ValueError, match="row 1 .*joints \\[1, 2\\]"):
        mask_to_label([[0, 0, 0, 0, 0, 1], [1, 1, 0, 0, 0, 0]], SF_LABELS)
    with pytest.raises(ValueError, match="matches no label"):
        mask_to_label([0, 0, 0, 0, 1, 1])


@pytest.mark.parametrize(
    "masks", [np.zeros(5, bool), np.zeros((2, 7), bool), np.zeros((1, 2, 6), bool)]
)
def test_mask_wrong_shape_raises(masks):
    with pytest.raises(ValueError, match="shape"):
        mask_to_label(masks)


def test_mask_non_boolean_raises():
    with pytest.raises(ValueError, match="booleans"):
        mask_to_label([0, 2, 0, 0, 0, 0])


@pytest.mark.parametrize("faults", [[0, 7, 0, 0, 0, 0], [-1, 0, 0, 0, 0, 0], [0.5, 0, 0, 0, 0, 0]])
def test_fault_code_outside_range_raises(faults):
    with pytest.raises(ValueError, match="fault codes"):
        faults_to_mask(faults)
    with pytest.raises(ValueError, match="fault codes"):
        fault_label(faults)


@pytest.mark.parametrize("faults", [np.zeros(5, int), np.zeros((3, 4), int)])
def test_fault_vector_wrong_shape_raises(faults):
    with pytest.raises(ValueError, match="shape"):
        faults_to_mask(faults)
    with pytest.raises(ValueError, match="shape"):
        format_fault_spec(faults)


@pytest.mark.parametrize("name", ["OFX", "JF7", "7", "", "OF OF"])
def test_unknown_fault_type_raises(name):
    with pytest.raises(ValueError, match="unknown fault type"):
        fault_code(name)


@pytest.mark.parametrize(
    "spec, match",
    [
        ("0=IF", "outside 1-6"),
        ("7=OFY", "outside 1-6"),
        ("2=OFX", "unknown fault type"),
        ("2", "JOINT=TYPE"),
        ("2=IF,", "JOINT=TYPE"),
        ("a=IF", "not an integer"),
        ("2=IF,2=OFY", "twice"),
    ],
)
def test_bad_fault_spec_raises(spec, match):
    with pytest.raises(ValueError, match=match):
        parse_fault_spec(spec)


def test_each_fault_type_names_its_bearing_locations_apart_from_the_housing_direction():
    assert labels.fault_locations("OFZ") == labels.fault_locations("OFY") == ("outer race",)
    assert labels.fault_locations(4) == ("inner race", "outer race")
    assert labels.fault_locations("BF") == ("ball",) and labels.fault_locations(0) == ()
    assert {loc for f in labels.PLANT_FAULT_TYPES for loc in f.locations} == set(
        labels.FAULT_LOCATIONS)
    with pytest.raises(ValueError, match="unknown fault type"):
        labels.fault_locations("XF")
    with pytest.raises(ValueError, match="fault codes must be in 0-6"):
        labels.fault_locations(9)

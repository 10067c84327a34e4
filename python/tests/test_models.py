# Forecaster, Classifier and load_dataset: model files written here byte by byte in the
# safetensors layout, with outputs known in closed form, and a data set compared with its raw
# array files.
import json
import struct

import numpy as np
import pytest

import maherp


def write_safetensors(path, metadata, tensors):
    header = {"__metadata__": metadata}
    data = b""
    for name, array in tensors.items():
        a = np.ascontiguousarray(array, dtype="<f4")
        header[name] = {"dtype": "F32", "shape": list(a.shape), "data_offsets": [len(data), len(data) + a.nbytes]}
        data += a.tobytes()
    text = json.dumps(header).encode()
    text += b" " * (-len(text) % 8)
    path.write_bytes(struct.pack("<Q", len(text)) + text + data)


CHANNELS = ["q1", "q2", "q3"]


@pytest.fixture
def constant_velocity(tmp_path):
    cov = np.stack([np.eye(3) * 0.5, np.eye(3) * 2.0])
    path = tmp_path / "cv.safetensors"
    write_safetensors(path, {"architecture": "constant_velocity", "labels": '["a","b"]',
                             "channels": json.dumps(CHANNELS), "window": "4", "horizon": "5"},
                      {"residual_covariance": cov})
    return path


def test_constant_velocity_closed_form(constant_velocity):
    f = maherp.Forecaster(constant_velocity)
    assert (f.architecture, f.labels, f.channels, f.window, f.horizon) == (
        "constant_velocity", ["a", "b"], CHANNELS, 4, 5)
    window = np.array([[0, 0, 0], [1, 2, 3], [2, 4, 5], [3, 5, 8]], dtype=np.float32)
    out = f.forecast(window, "a")
    assert out.shape == (5, 3) and out.dtype == np.float32
    # x̂_{W-1+s} = x_{W-1} + s (x_{W-1} - x_{W-2})
    expected = window[-1] + np.arange(1, 6)[:, None] * (window[-1] - window[-2])
    np.testing.assert_allclose(out, expected, rtol=1e-6)
    np.testing.assert_allclose(f.forecast(window.astype(np.float64), 1, steps=2), expected[:2], rtol=1e-6)
    np.testing.assert_array_equal(f.residual_covariance("b"), np.eye(3, dtype=np.float32) * 2)


def test_forecaster_errors(constant_velocity, tmp_path):
    f = maherp.Forecaster(constant_velocity)
    with pytest.raises(ValueError, match=r"shape \(4, 3\), not \(3, 3\)"):
        f.forecast(np.zeros((3, 3), dtype=np.float32), "a")
    with pytest.raises(ValueError, match="floating-point"):
        f.forecast(np.zeros((4, 3), dtype=np.int32), "a")
    with pytest.raises(ValueError, match="steps"):
        f.forecast(np.zeros((4, 3)), "a", steps=6)
    with pytest.raises(KeyError):
        f.forecast(np.zeros((4, 3)), "zzz")
    with pytest.raises(FileNotFoundError):
        maherp.Forecaster(tmp_path / "missing.safetensors")
    (tmp_path / "junk.safetensors").write_bytes(b"\x08\0\0\0\0\0\0\0{}")
    with pytest.raises(maherp.FormatError):
        maherp.Forecaster(tmp_path / "junk.safetensors")
    with pytest.raises(maherp.FormatError):
        maherp.Classifier(constant_velocity)  # a forecaster is no classifier


def zero_classifier(path, head_bias, d=8, ffn=16, max_length=20):
    # Every weight 0 but the head's bias: the final LayerNorm (weight 0, bias 0) gives 0 for every
    # token, so p(class | window) = softmax(head.bias) whatever the window.
    L = len(head_bias)
    z = np.zeros
    tensors = {"input.weight": z((d, 6)), "input.bias": z(d), "position": z((max_length, d))}
    p = "layers.0."
    for n in ["norm1", "norm2"]:
        tensors[p + n + ".weight"] = np.ones(d)
        tensors[p + n + ".bias"] = z(d)
    tensors.update({p + "attention.qkv.weight": z((3 * d, d)), p + "attention.qkv.bias": z(3 * d),
                    p + "attention.out.weight": z((d, d)), p + "attention.out.bias": z(d),
                    p + "ffn.in.weight": z((ffn, d)), p + "ffn.in.bias": z(ffn),
                    p + "ffn.out.weight": z((d, ffn)), p + "ffn.out.bias": z(d),
                    "final_norm.weight": z(d), "final_norm.bias": z(d),
                    "head.weight": z((L, d)), "head.bias": np.array(head_bias), "prior": np.full(L, 1.0 / L)})
    meta = {"architecture": "transformer_classifier", "labels": json.dumps([f"c{i}" for i in range(L)]),
            "channels": json.dumps(CHANNELS), "window": "10", "max_length": str(max_length),
            "d_model": str(d), "heads": "2", "layers": "1", "ffn": str(ffn),
            "normalisation_mean": "[0,0,0]", "normalisation_std": "[1,1,1]", "normalisation_delta_std": "[1,1,1]"}
    write_safetensors(path, meta, tensors)


def test_classifier_closed_form(tmp_path):
    bias = [0.5, -1.0, 2.0]
    zero_classifier(tmp_path / "c.safetensors", bias)
    c = maherp.Classifier(tmp_path / "c.safetensors")
    assert c.classes == ["c0", "c1", "c2"] and c.max_length == 20
    np.testing.assert_allclose(c.prior, 1 / 3, rtol=1e-6)
    softmax = np.exp(bias) / np.exp(bias).sum()
    rng = np.random.default_rng(1)
    for n in (1, 7, 20):
        p = c.classify(rng.normal(size=(n, 3)).astype(np.float32))
        assert p.dtype == np.float32
        np.testing.assert_allclose(p, softmax, rtol=1e-5)
    with pytest.raises(ValueError, match=r"1 <= n <= 20"):
        c.classify(np.zeros((21, 3)))
    with pytest.raises(ValueError, match=r"shape \(n, 3\)"):
        c.classify(np.zeros((5, 2)))


@pytest.fixture(scope="module")
def dataset_dir(tmp_path_factory, cli):
    d = tmp_path_factory.mktemp("data") / "reaching"
    cli("simulate", "-o", d, "--per-label", 1, "--noise", "0", "-q")
    return d


def test_load_dataset_views_match_the_files(dataset_dir):
    ds = maherp.load_dataset(dataset_dir, "D-0")
    manifest = json.loads((dataset_dir / "manifest.json").read_text())
    assert ds["name"] == "D-0" and ds["dt"] == manifest["dt"] and ds["samples"] == manifest["samples"]
    assert list(ds["labels"]) == manifest["labels"]
    for label, arrays in ds["labels"].items():
        for name in ("q", "wrist", "target"):
            raw = np.fromfile(dataset_dir / label / f"{name}.f64", dtype="<f8")
            np.testing.assert_array_equal(arrays[name].ravel(), raw)
        assert arrays["q"].shape == (1, ds["samples"], 3)
        assert arrays["q"].base is not None  # a view of the loaded data, not a copy
        assert arrays["test"].dtype == np.bool_
    # The views keep the data alive after the dict is gone.
    q = ds["labels"]["I_to_A"]["q"]
    del ds
    assert np.isfinite(q).all()


def test_load_dataset_errors(dataset_dir, tmp_path):
    with pytest.raises(FileNotFoundError):
        maherp.load_dataset(tmp_path / "none", "D-0")
    with pytest.raises(maherp.FormatError, match="D-99"):
        maherp.load_dataset(dataset_dir, "D-99")

"""A policy exported with `sacrwb export --format safetensors`, in numpy alone (docs/python.md).

Debian 12 has no safetensors package; the format is simple enough to read here: an 8-byte
little-endian header length, a JSON header giving each tensor's dtype, shape and byte range,
then the raw little-endian data. The exporter puts the architecture and the run's config into
the header's __metadata__.

    policy = NumpyPolicy("exported/policy.safetensors")
    actions = policy(observations)   # (obs_dim,) -> (1,), (n, obs_dim) -> (n,)
"""
import json
import struct

import numpy as np

_DTYPES = {"F32": np.float32, "F64": np.float64, "F16": np.float16, "I64": np.int64,
           "I32": np.int32}


def load_safetensors(path):
    """Returns ({name: numpy array}, {metadata key: string}) of a safetensors file."""
    with open(path, "rb") as f:
        blob = f.read()
    if len(blob) < 8:
        raise ValueError(f"{path}: not a safetensors file (shorter than its header length)")
    (size,) = struct.unpack("<Q", blob[:8])
    if 8 + size > len(blob):
        raise ValueError(f"{path}: header of {size} bytes runs past the end of the file")
    header = json.loads(blob[8:8 + size].decode("utf-8"))
    data = memoryview(blob)[8 + size:]
    metadata = header.pop("__metadata__", {})
    tensors = {}
    for name, t in header.items():
        if t["dtype"] not in _DTYPES:
            raise ValueError(f"{path}: tensor {name} has dtype {t['dtype']}, not one of "
                             f"{', '.join(_DTYPES)}")
        begin, end = t["data_offsets"]
        if not 0 <= begin <= end <= len(data):
            raise ValueError(f"{path}: tensor {name} lies outside the data")
        dtype = np.dtype(_DTYPES[t["dtype"]]).newbyteorder("<")
        array = np.frombuffer(data[begin:end], dtype=dtype)
        tensors[name] = array.reshape(t["shape"]).astype(dtype.newbyteorder("="))
    return tensors, metadata


class NumpyPolicy:
    """The exported SAC actor's deterministic action tanh(mean), in [-1, 1]: the forward pass of
    sacrwb's SquashedGaussianActor (Linear and ReLU layers, the first output the mean)."""

    def __init__(self, path):
        self.tensors, self.metadata = load_safetensors(path)
        if self.metadata.get("format") != "sacrwb-policy":
            raise ValueError(f"{path}: not a policy exported by `sacrwb export`")
        self.architecture = json.loads(self.metadata["architecture"])
        if self.architecture["kind"] != "squashed_gaussian_mlp":
            raise ValueError(f"{path}: architecture {self.architecture['kind']} is not supported")
        self.obs_dim = int(self.architecture["obs_dim"])
        self.layers = [(self.tensors[f"{name}.weight"], self.tensors[f"{name}.bias"])
                       for name in self.architecture["layers"]]

    def mean_log_std(self, obs):
        """The Gaussian's mean and clipped log-std of u, each (n,), for (n, obs_dim) inputs."""
        y = np.asarray(obs, dtype=np.float32)
        for k, (w, b) in enumerate(self.layers):
            y = y @ w.T + b
            if k + 1 < len(self.layers):
                y = np.maximum(y, 0.0)
        a = self.architecture
        return y[:, 0], np.clip(y[:, 1], a["log_std_min"], a["log_std_max"])

    def __call__(self, obs):
        x = np.asarray(obs, dtype=np.float32)
        if x.ndim not in (1, 2) or x.shape[-1] != self.obs_dim:
            raise ValueError(f"observations must have shape ({self.obs_dim},) or "
                             f"(n, {self.obs_dim}), not {x.shape}")
        mean, _ = self.mean_log_std(x.reshape(-1, self.obs_dim))
        return np.tanh(mean).astype(np.float32)

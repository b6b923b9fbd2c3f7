"""Dataclass configs, stored inside every checkpoint so a model file rebuilds itself."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

__all__ = ["ModelConfig", "TrainConfig", "MODEL_KINDS"]

MODEL_KINDS = ("tcn", "fcnn", "fcnn5", "cnn", "lstm", "transformer")


@dataclass
class ModelConfig:
    kind: str = "tcn"
    grid_rows: int = 4
    grid_cols: int = 7
    n_outputs: int = 10
    window: int = 60  # frames of history the model sees (TCN: its receptive field)
    # TCN (the paper's): 2-D conv stack per frame, then causal dilated 1-D convolutions
    conv_channels: int = 8
    band_gap_rows: int = 3  # zero rows between the two bands: 4x7 -> 7x7 maps
    tcn_channels: int = 64
    kernel: int = 10
    dilations: tuple = (1, 2, 4)
    dropout: float = 0.1
    # baselines
    fc_hidden: int = 224
    fc_layers: int = 8
    fc5_hidden: int = 64
    fc5_layers: int = 4
    cnn_fc: tuple = (324, 120, 54)
    lstm_hidden: int = 54
    lstm_layers: int = 3
    lstm_fc: tuple = (54, 112, 54)
    tf_heads: int = 4
    tf_blocks: int = 5
    tf_fc: tuple = (1680, 840)

    @property
    def n_inputs(self) -> int:
        return self.grid_rows * self.grid_cols

    @property
    def receptive_field(self) -> int:
        if self.kind == "tcn":
            return 1 + (self.kernel - 1) * sum(self.dilations)
        if self.kind in ("lstm", "transformer"):
            return self.window
        return 1

    def as_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict) -> ModelConfig:
        d = dict(d)
        for k in ("dilations", "cnn_fc", "lstm_fc", "tf_fc"):
            if k in d:
                d[k] = tuple(d[k])
        return cls(**d)


@dataclass
class TrainConfig:
    epochs: int = 30
    lr: float = 1e-3
    weight_decay: float = 1e-4
    batch_chunks: int = 8  # sequence chunks per step (TCN)
    chunk: int = 256  # frames per chunk; loss counted after the receptive-field warm-up
    batch_windows: int = 256  # windows per step (window-trained models)
    noise_std: float = 0.05  # Gaussian augmentation, in normalised input units
    patience: int = 5  # early stopping on validation sessions
    seed: int = 0
    device: str = "auto"
    max_steps_per_epoch: int = 0  # 0: a full pass over the data
    threads: int = 0  # 0: torch default
    freeze_batchnorm: bool = False  # batch-norm layers keep their running statistics (fine-tuning)
    augment: dict = field(default_factory=dict)  # augment.Augment's fields: the band's physics per donning
    label_lead_s: float = 0.0  # learn the label this much later: undoes the glove's delay (model_export/README.md)
    extra: dict = field(default_factory=dict)

    def as_dict(self) -> dict:
        return asdict(self)

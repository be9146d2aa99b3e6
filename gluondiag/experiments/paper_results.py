"""The paper's published results (Tables 5, 8 and 9), to print beside ours.

Figures 11 and 12 (accuracies of the comparison models) are bar charts whose values the
text does not give; only their ranking is stated (LSTM, then RNN, above BPNN, SVM and NBC
in stage 1; DCNN highest in stage 2).
"""

import numpy as np

# (precision, recall, F1) per label: {dataset: {motion: {label: (p, r, f1)}}}.
TABLE5_LSTM = {
    "sf": {
        1: {"Norm": (0.9780, 1.0000, 0.9889), "SF1": (1.0000, 0.9975, 0.9987),
            "SF2": (0.9895, 0.9450, 0.9668), "SF3": (0.9901, 0.9975, 0.9938),
            "SF4": (1.0000, 0.9925, 0.9962), "SF5": (0.9513, 0.9775, 0.9642),
            "SF6": (0.9774, 0.9750, 0.9762)},
        2: {"Norm": (0.9950, 0.9950, 0.9950), "SF1": (0.9950, 0.9975, 0.9963),
            "SF2": (0.9852, 0.9975, 0.9913), "SF3": (0.9975, 1.0000, 0.9988),
            "SF4": (0.9975, 0.9925, 0.9950), "SF5": (1.0000, 0.9975, 0.9987),
            "SF6": (0.9949, 0.9850, 0.9899)},
    },
    "mf": {
        1: {"Norm": (0.9707, 0.9950, 0.9827), "MF1": (0.9973, 0.9175, 0.9557),
            "MF2": (0.9875, 0.9900, 0.9888), "MF3": (0.9366, 0.9975, 0.9661),
            "MF4": (1.0000, 0.9825, 0.9912), "MF5": (1.0000, 1.0000, 1.0000),
            "MF6": (0.9925, 0.9975, 0.9950)},
        2: {"Norm": (0.9974, 0.9525, 0.9744), "MF1": (0.9515, 0.9800, 0.9655),
            "MF2": (0.9779, 0.9950, 0.9864), "MF3": (0.9602, 0.8450, 0.8989),
            "MF4": (0.9975, 0.9975, 0.9975), "MF5": (0.8753, 1.0000, 0.9335),
            "MF6": (0.9872, 0.9625, 0.9747)},
    },
}

# Table 9 names the healthy label "Norm"; ours is JF0.
TABLE9_DCNN = {
    "jf-sf": {
        1: {"JF0": (1.0000, 1.0000, 1.0000), "JF1": (0.9900, 0.9900, 0.9900),
            "JF2": (1.0000, 0.9900, 0.9950), "JF3": (0.9900, 1.0000, 0.9950),
            "JF4": (1.0000, 1.0000, 1.0000), "JF5": (1.0000, 1.0000, 1.0000)},
        2: {"JF0": (0.9901, 1.0000, 0.9950), "JF1": (1.0000, 1.0000, 1.0000),
            "JF2": (1.0000, 0.9800, 0.9899), "JF3": (1.0000, 0.8900, 0.9418),
            "JF4": (1.0000, 1.0000, 1.0000), "JF5": (0.8929, 1.0000, 0.9434)},
    },
    "jf-mf": {
        1: {"JF0": (0.9588, 1.0000, 0.9789), "JF1": (1.0000, 1.0000, 1.0000),
            "JF2": (1.0000, 1.0000, 1.0000), "JF3": (0.9787, 0.9583, 0.9684),
            "JF4": (1.0000, 0.9811, 0.9905), "JF5": (1.0000, 1.0000, 1.0000)},
        2: {"JF0": (1.0000, 0.9892, 0.9946), "JF1": (0.9688, 0.9300, 0.9490),
            "JF2": (0.9891, 0.9579, 0.9733), "JF3": (1.0000, 0.9479, 0.9733),
            "JF4": (1.0000, 0.9151, 0.9557), "JF5": (0.8333, 1.0000, 0.9091)},
    },
}

# Table 8: backbone -> (training accuracy, test accuracy, parameters), SF dataset. The paper's
# header prints "Training Accuracy" twice; the second column is read as the test accuracy.
TABLE8_BACKBONES = {
    "Xception": (1.0, 1.0, 22_190_480),
    "MobileNet": (0.9911, 0.9983, 3_538_984),
    "DenseNet121": (0.9967, 0.9983, 8_062_504),
    "Resnet50": (0.9967, 1.0, 25_636_712),
    "InceptionV3": (0.9959, 0.9967, 23_851_784),
    "InceptionResNetV2": (0.9937, 0.9967, 55_873_736),
}


def published_accuracy(stage: int, preset: str, model: str, motion: int = 1):
    """The paper's accuracy of its headline model on a dataset (the mean recall of its Table 5
    or 9: the accuracy on its balanced test sets), or "-" for another model."""
    headline, table = ("LSTM", TABLE5_LSTM) if stage == 1 else ("DCNN", TABLE9_DCNN)
    if model != headline:
        return "-"
    return float(np.mean([recall for _, recall, _ in table[preset][motion].values()]))

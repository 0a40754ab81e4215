track:
  kalman:
    model: "off"
  siam:
    backbone_onnx: ""

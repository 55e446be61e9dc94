"""Pure numeric core: complex numpy arrays in, complex numpy arrays out.

A contour is a complex array ``z`` of shape ``(N,)`` (``x + 1j*y``) whose samples run once around a
closed outline; batches add leading axes. Descriptors are ``np.fft.fft(z) / N`` (the paper's eq. 12)
indexed by signed frequency ``np.fft.fftfreq(N, 1/N)``. Nothing here reads files, SVG or YAML.
"""
